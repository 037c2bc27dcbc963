start untuck
rate 0.5
s1-2.5 1s
