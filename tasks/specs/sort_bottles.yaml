# yaml-language-server: $schema=../task_spec.schema.json
# Three coloured bottles, each to the region of its colour. The blue bottle starts in the red
# region, which has room for one bottle. The spec does not say so: a plan that brings the red
# bottle first finds every place pose in the red region colliding with the blue bottle, the
# pipeline learns (occupies blue_bottle red_region), and the next plan clears the red region
# first.
name: sort_bottles
description: Each bottle to the region of its colour; the red region starts with the blue bottle in it.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.2, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: red_bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.5, -0.05]}
    color: red
    movable: true
    mass: 0.5
  - name: green_bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.6, 0.1]}
    color: green
    movable: true
    mass: 0.5
  - name: blue_bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.45, 0.3]}
    color: blue
    movable: true
    mass: 0.5

regions:
  - {name: red_region, support: table, center: [0.45, 0.3], size: [0.06, 0.06]}
  - {name: green_region, support: table, center: [0.6, 0.3], size: [0.06, 0.06]}
  - {name: blue_region, support: table, center: [0.45, -0.3], size: [0.06, 0.06]}

goal:
  - on(red_bottle, red_region)
  - on(green_bottle, green_region)
  - on(blue_bottle, blue_region)

planning:
  solutions: 1
  timeout: 120
  seed: 0
