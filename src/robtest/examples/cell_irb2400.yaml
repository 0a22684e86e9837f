# The welding cell of cell.yaml laid out for an ABB IRB 2400-10 (reach 1.55 m): 14 targets on a
# table, a fixture and a rack around the arm, every zone kind, a torch with a real TCP offset.
# Every move of a plan is one the arm can follow on one branch, proved along its whole length
# (docs/arms.md). Try `cost: joint_travel` or `cost: time` for costs that stress the arm.
robtest: 1
name: cell_irb2400
arm: abb_irb2400
base: {at: [0, 0, 0], orientation: [1, 0, 0, 0]}       # the arm's base is the cell's frame
# a torch: the TCP 330 mm along the flange's axis, 40 mm aside, the nozzle tilted 20 degrees
tool: {at: [40, 0, 330], orientation: [0.9848078, 0, 0.1736482, 0]}
kinematics: {joint_margin: 2, wrist_margin: 5, shoulder_margin: 100, elbow_margin: 5}
workspace:
  sphere: {center: [0, 0, 615], radius: 1800}
zones:
  - name: robot                                        # the base and the lower arm's column
    cylinder: {from: [0, 0, -100], to: [0, 0, 500], radius: 250}
  - name: table
    box: {min: [700, -500, -100], max: [1300, 500, 250]}
  - name: cabinet
    box: {center: [-400, -900, 400], size: [400, 300, 800], orientation: [0.9239, 0, 0, 0.3827]}
  - name: lamp
    sphere: {center: [400, 800, 1400], radius: 150}
  - name: pipe
    capsule: {from: [-600, 900, 1450], to: [1400, 900, 1450], radius: 60}
clearance: 20
# the arm's links are checked against every zone but the arm's own column (docs/collisions.md)
arm_links: {ignore_zones: [robot]}
points:                                                # the torch down unless an orientation is given
  - {name: p10, at: [800, -350, 300]}
  - {name: p20, at: [1000, -150, 300]}
  - {name: p30, at: [1200, 200, 300], orientation: [0, 0.9659, 0, 0.2588]}
  - {name: p40, at: [900, 350, 300]}
  - {name: p50, at: [600, 600, 500], orientation: [0, 0.9239, 0.3827, 0]}
  - {name: p60, at: [200, 900, 700], orientation: [0, 0.7071, 0.7071, 0]}
  - {name: p70, at: [-300, 800, 600]}
  - {name: p80, at: [-700, 300, 500]}
  - {name: p90, at: [-600, -400, 900]}
  - {name: p100, at: [300, -800, 800], orientation: [0, 0.9239, -0.3827, 0]}
  - {name: p110, at: [700, -500, 1000], orientation: [0.5, 0.5, 0.5, 0.5]}
  - {name: p120, at: [1100, 0, 900], orientation: [0.5, 0.5, 0.5, 0.5]}
  - {name: p130, at: [800, 400, 1000]}
  - {name: p140, at: [700, 100, 1100]}
search:
  start: p10
  time_limit: 10
program:
  module: cell_stress
  speed: v500
  zone: fine
  tool: torch
