start untuck
s1- e1+ s1+ 1s
