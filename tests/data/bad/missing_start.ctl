arm left
s1- 1s
