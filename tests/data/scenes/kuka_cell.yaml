robtest: 1
name: kuka cell  # five reachable points of a KUKA KR 6 R900 (tests: KRL outputs)
workspace: {sphere: {center: [0, 0, 400], radius: 2000}}
arm: kuka_kr6_r900_2
points:
  - {name: a, at: [500, -150, 300]}
  - {name: b, at: [550, 0, 350]}
  - {name: c, at: [500, 150, 300]}
  - {name: d, at: [600, 100, 250]}
  - {name: e, at: [600, -100, 250]}
program: {module: kcell}
