# Hello, please listen to me: the sentence the paper first planned (its section 4), Baxter's
# left arm. ASL HELLO, PLEASE, LISTEN, ME (facts: /work/shared/reference/baxter.md, section 4;
# docs/gold-standard.md). Inputs 1-9 are the bundled "Hello, please" (gold.ctl). LISTEN: the
# hand goes back up beside the head, at the ear, and the finger curls are stood in for by
# wrist-pitch (w1) nods, done twice (the repeated subtasks, green boxes of the paper's
# Figure 1). ME: the hand comes down in front of the chest, the wrist points it back at the
# chest, and a short elbow bend taps toward it. 20 inputs, 35.1 s; checked against the
# PyBullet model (no contact; at least 8.5 cm from the body with the geometric guard).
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
wait 0.6s

part Listen
w1-0.633 1.2s             # turn the palm away from the chest
wait 0.5s
s1+0.39 e0-0.656 3.2s     # raise the hand beside the ear
wait 0.5s
e0+0.25 e1+0.4 1.0s       # cup the hand at the ear
wait 0.5s
w1+0.5 0.4s               # curl the fingers
wait 0.3s
w1-0.5 0.4s               # open the fingers
wait 0.3s
w1+0.5 0.4s               # curl the fingers
wait 0.3s
w1-0.5 0.4s               # open the fingers
wait 0.6s

part Me
e0-0.25 e1-0.4 1.0s       # move the hand away from the ear
wait 0.5s
s1-0.39 e0+0.656 3.2s     # sweep the hand down to the chest
wait 0.5s
w1+0.633 1.2s             # point at the chest
wait 0.4s
e1+0.25 0.4s              # tap the chest
