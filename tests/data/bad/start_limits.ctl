start 0 -0.55 0 90 0 1.26 0  # degrees by mistake
s1- 1s
