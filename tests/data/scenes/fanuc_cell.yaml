robtest: 1
name: fanuc cell  # the same points for a FANUC LR Mate 200iD (tests: TP outputs)
workspace: {sphere: {center: [0, 0, 400], radius: 2000}}
arm: fanuc_lrmate200id
points:
  - {name: a, at: [500, -150, 300]}
  - {name: b, at: [550, 0, 350]}
  - {name: c, at: [500, 150, 300]}
  - {name: d, at: [600, 100, 250]}
  - {name: e, at: [600, -100, 250]}
program: {module: fcell}
