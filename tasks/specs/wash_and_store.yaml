# yaml-language-server: $schema=../task_spec.schema.json
# An HTN task: the cup must end clean and in the cupboard. The HTN methods of the manipulation
# domain (symbolic/domains/manipulation_methods.yaml) decompose "clean it" into: bring it to the
# washer's slot, let the washer run (wash: the arm waits clear of it), and then "store it"
# into: take it out and put it on the cupboard's shelf, under the cupboard's top. The same
# problem searched with A* gives the same five actions.
name: wash_and_store
description: Wash the cup in the washer, then store it in the cupboard.
robot: panda
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.2, 0.2]}
    pose: {xyz: [0.5, 0.0, 0.1]}
    color: brown
    role: support
  - name: cup
    shape: {type: cylinder, radius: 0.033, length: 0.1}
    pose: {on: table, xy: [0.55, -0.05]}
    color: white
    movable: true
    mass: 0.2
  # the washer: a machine on the table whose top is the rack; the cup goes into its slot
  - name: washer
    shape: {type: box, size: [0.22, 0.22, 0.08]}
    pose: {on: table, xy: [0.45, 0.32]}
    color: grey
    role: support
    washes: true
  # the cupboard: a shelf with a top over it and a back wall, open towards the robot
  - name: shelf
    shape: {type: box, size: [0.22, 0.26, 0.1]}
    pose: {on: table, xy: [0.45, -0.34]}
    color: yellow
    role: support
  - name: cupboard_top
    shape: {type: box, size: [0.22, 0.26, 0.02]}
    pose: {xyz: [0.45, -0.34, 0.64]}
    color: yellow
  - name: cupboard_back
    shape: {type: box, size: [0.02, 0.26, 0.36]}
    pose: {xyz: [0.57, -0.34, 0.47]}
    color: yellow

regions:
  - {name: washer_slot, support: washer, center: [0.45, 0.32], size: [0.04, 0.04], exclusive: true}
  - {name: cupboard, support: shelf, center: [0.43, -0.34], size: [0.06, 0.06]}

goal:
  - clean(cup)
  - on(cup, cupboard)

planning:
  symbolic: {htn: true}
  solutions: 1
  timeout: 120
  seed: 0
