start untuck
speed 0.5
s1- 1s
