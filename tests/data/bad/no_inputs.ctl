arm left
start untuck
wait 1s
