# yaml-language-server: $schema=../task_spec.schema.json
# The Sussman anomaly: C stands on A, B on the table; the goal is A on B on C. Achieving the
# goals one at a time in the order given undoes one of them; the symbolic planner orders the
# actions (unstack C, put C down, B onto C, A onto B) and the stages stack the blocks.
name: blocks_sussman
description: Three blocks, C on A; stack A on B on C (the Sussman anomaly).
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: a
    shape: {type: box, size: [0.05, 0.05, 0.05]}
    pose: {on: table, xy: [0.45, -0.2]}
    color: red
    movable: true
    mass: 0.1
  - name: c
    shape: {type: box, size: [0.05, 0.05, 0.05]}
    pose: {on: a, xy: [0.45, -0.2]}
    color: blue
    movable: true
    mass: 0.1
  - name: b
    shape: {type: box, size: [0.05, 0.05, 0.05]}
    pose: {on: table, xy: [0.45, 0.2]}
    color: green
    movable: true
    mass: 0.1

goal:
  - on(a, b)
  - on(b, c)

planning:
  actions:
    pick: {from_above: true}
    place: {samples: 4, area: [0.35, 0.6, -0.3, 0.3]}
  solutions: 1
  timeout: 120
  seed: 0
