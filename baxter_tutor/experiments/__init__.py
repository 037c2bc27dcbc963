"""The paper's experiments, run end to end on simulated people.

- :mod:`baxter_tutor.experiments.learning`: robot learning from demonstration (the paper's
  section 4, Figure 2): DBA-only against the semantic dialogue with a simulated expert.

Core code: no UI imports; matplotlib is imported lazily (Agg) only to draw the plots.
"""
