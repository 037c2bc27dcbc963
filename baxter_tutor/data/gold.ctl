# Hello, please: the gold standard (ASL "HELLO" then "PLEASE"), Baxter's left arm.
# 9 control inputs from the untuck pose, each moving one right-stick pair of joints of the
# SDK gamepad cycle (s0,s1) (s1,e0) (e0,e1) (e1,w0) (w0,w1) ... with short pauses between.
# Design, hand positions and pictures: docs/gold-standard.md.
arm left
start untuck
rate 0.5

part Hello
s1+0.61 e0-0.457 3.2s     # lift the hand up in front
wait 0.5s
e1+0.148 w0-0.619 2.0s    # bring the hand beside the head
wait 0.5s
e0-0.25 e1-0.4 1.0s       # salute outward
wait 0.6s

part Please
s1-0.39 e0+0.656 3.2s     # sweep the hand down to the chest
wait 0.5s
w1+0.633 1.2s             # turn the palm to the chest
wait 0.5s
s0-0.1825 s1-0.446 0.8s   # circle: up and in
wait 0.3s
s0-0.1825 s1+0.446 0.8s   # circle: across and down
wait 0.3s
s0+0.1825 s1+0.446 0.8s   # circle: down and out
wait 0.3s
s0+0.1825 s1-0.446 0.8s   # circle: up to close
