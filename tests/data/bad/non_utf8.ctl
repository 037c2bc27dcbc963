start untuck
s1- 1s  # café
