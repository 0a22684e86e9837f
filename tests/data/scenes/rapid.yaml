robtest: 1
name: rapid-targets
workspace:
  sphere: {center: [0, 0, 300], radius: 800}
points: {rapid: targets.mod}
