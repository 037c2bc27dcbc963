start home
s1- 1s
