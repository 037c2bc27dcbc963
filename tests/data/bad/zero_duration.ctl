start untuck
s1- 0s
