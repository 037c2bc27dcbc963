start untuck
s1- e1+ 1.2 sec
