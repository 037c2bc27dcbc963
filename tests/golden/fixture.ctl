# A fixed "learned motion" for the in-process golden transcripts (tests/test_transcripts.py):
# the transcripts' dialogue then does not change when the learning pipeline does. Its
# segments are exactly its steps (each control input, each wait). 12 inputs and one long
# hold make 13 questions; the short waits are skipped (still, < 1 s).
arm left
start untuck
rate 0.5
part Hello
s1+0.58 e0-0.456 2.0s     # lift the hand
wait 1.2s                 # a long hold: asked about
w0-0.5 w1+0.3 0.8s       # beside the head
wait 0.4s
e0-0.415 e1-0.486 1.0s    # salute
wait 0.4s
e0+0.415 e1+0.486 1.0s    # salute back
wait 0.4s
part Please
s1-0.233 e0+0.649 1.5s    # sweep down
wait 0.4s
w0+0.422 w1+0.486 1.0s    # palm to the chest
wait 0.4s
s1-0.49 e0+0.156 0.6s     # circle: up
wait 0.3s
s1-0.49 e0-0.156 0.6s     # circle: across
wait 0.3s
s1+0.49 e0-0.156 0.6s     # circle: down
wait 0.3s
s1+0.49 e0+0.156 0.6s     # circle: back
wait 0.3s
w1-0.486 0.8s             # palm out
wait 0.4s
e1-0.3 1.0s               # arm out
