# yaml-language-server: $schema=../task_spec.schema.json
# The pick_place task written as an explicit stage tree (MTC's way) instead of a goal: the
# user chooses the stages; the goal is then only checked on each solution's final scene.
name: pick_place_stages
description: The bottle moved to the right region by a stage tree written by hand.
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

stages:
  type: serial
  name: pick and place
  children:
    - {type: current_state, name: start}
    - {type: connect, name: move to pick, time_limit: 2.0}
    - {type: pick, name: pick, object: bottle, ik_solutions: 2}
    - {type: connect, name: move to place}
    - {type: place, name: place, object: bottle, "on": right_region, yaws: 4}

planning:
  solutions: 2
  timeout: 60
  seed: 0
