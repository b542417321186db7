# yaml-language-server: $schema=../task_spec.schema.json
# Pick a bottle off the left of a table and stand it in a region on the right.
name: pick_place
description: The Panda moves a bottle from one spot on the table to a region on its right.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.5, -0.2]}
    color: blue
    movable: true
    mass: 0.5
    friction: 0.8

regions:
  - name: right_region
    support: table
    center: [0.5, 0.25]
    size: [0.12, 0.12]

goal:
  - on(bottle, right_region)

planning:
  solutions: 1
  timeout: 60
  seed: 0
