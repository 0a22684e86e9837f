# Four points on a square around a central robot body; points from a CSV file,
# directed costs from a table.
robtest: 1
name: square
workspace:
  sphere: {center: [0, 0, 300], radius: 800}
zones:
  - name: robot
    cylinder: {from: [0, 0, -100], to: [0, 0, 400], radius: 100}
clearance: 10
points: {csv: points.csv}
cost: {table: costs.csv}
search: {start: a, max_visits: 2, time_limit: 2.5, min_cost: 5}
program: {module: square_test, speed: 250, zone: z10, tool: gripper, wobj: wobj0,
          orientation: [0, 0, 1, 0], acceleration: 1500}
check: {max_deviation: 0.5, max_delay: 0.2}
