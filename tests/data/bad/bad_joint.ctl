arm left
start untuck
s1- 1s
x3+ 1.2s  # no such joint
