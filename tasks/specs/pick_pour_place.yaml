# yaml-language-server: $schema=../task_spec.schema.json
# The Panda at a table: it picks the bottle, pours it into the glass and stands it in the
# region on the right.
name: pick_pour_place
description: Pick the bottle, pour it into the glass, place it on the right.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.2, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.45, -0.3]}
    color: blue
    movable: true
    mass: 0.5
    friction: 0.8
    role: container
    holds: liquid
    liquid: {particles: 30, radius: 0.006}
  - name: glass
    shape: {type: cylinder, radius: 0.04, length: 0.1}
    pose: {on: table, xy: [0.55, 0.0]}
    color: glass
    role: container

regions:
  - name: right_region
    support: table
    center: [0.45, 0.3]
    size: [0.1, 0.1]

goal:
  - poured(bottle, glass)
  - on(bottle, right_region)

planning:
  solutions: 1
  timeout: 60
  seed: 0
