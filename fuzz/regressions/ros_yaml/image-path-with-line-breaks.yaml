image: /ÿ >tmp/m.pgm
resolution: 0.05
origin: [-1, 2.5, 0.1]
negate: true
occupied_thresh: 0.65
free_thresh: 0.196
mode: scale
