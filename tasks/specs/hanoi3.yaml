# yaml-language-server: $schema=../task_spec.schema.json
# The towers of Hanoi with three discs (square plates, small on middle on large) and three pegs
# (regions on the table that hold one disc directly: exclusive). Nothing in the spec states the
# rules: "a disc may go only on a larger one" comes from geometry ((fits-on o u): o's footprint
# is no larger than u's top), "one tower per peg" from the exclusive regions. The symbolic plan
# is the classic seven moves (14 actions); every disc is grasped from above. The one rule the
# spec states as facts: a disc is never put down on the table beside the pegs.
name: hanoi3
description: Move the tower of three discs from the left peg to the right peg, one disc at a time.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: large
    shape: {type: box, size: [0.07, 0.07, 0.04]}
    pose: {on: table, xy: [0.45, -0.22]}
    color: red
    movable: true
    mass: 0.15
  - name: middle
    shape: {type: box, size: [0.058, 0.058, 0.04]}
    pose: {on: large, xy: [0.45, -0.22]}
    color: green
    movable: true
    mass: 0.1
  - name: small
    shape: {type: box, size: [0.046, 0.046, 0.04]}
    pose: {on: middle, xy: [0.45, -0.22]}
    color: blue
    movable: true
    mass: 0.08

regions:
  - {name: left_peg, support: table, center: [0.45, -0.22], size: [0.02, 0.02], samples: 1, exclusive: true}
  - {name: middle_peg, support: table, center: [0.5, 0.0], size: [0.02, 0.02], samples: 1, exclusive: true}
  - {name: right_peg, support: table, center: [0.45, 0.22], size: [0.02, 0.02], samples: 1, exclusive: true}

goal:
  - on(large, right_peg)
  - on(middle, large)
  - on(small, middle)

planning:
  symbolic:
    facts:   # a disc goes on a peg or on another disc, never elsewhere on the table
      - cannot-place(large, table)
      - cannot-place(middle, table)
      - cannot-place(small, table)
  actions:
    pick: {from_above: true}
    place: {yaws: 2}   # square discs: two yaws a quarter turn apart cover every grasp
  solutions: 1
  timeout: 120
  seed: 0
