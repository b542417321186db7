# HTN methods for the manipulation domain (manipulation.pddl), SHOP style: methods are tried in
# order, their variables are bound against the state, and the planner backtracks on failure.
# "goal P ..." in a precondition tests whether (P ...) is part of the problem's goal.
# (Lists with ?variables are written one item a line: in a YAML flow list [...] a '?' ends
# an unquoted item.)
domain: manipulation
root: [achieve-goals]
methods:
  # -- the goals, one at a time: pouring first, then where things must end up --
  - name: pour-goal
    task: achieve-goals
    vars:
      - ?from - container
      - ?to - container
    precondition:
      - goal poured ?from ?to
      - not poured ?from ?to
    subtasks:
      - do-pour ?from ?to
      - achieve-goals
  - name: clean-goal
    task: achieve-goals
    vars:
      - ?o - movable
    precondition:
      - goal clean ?o
      - not clean ?o
    subtasks:
      - do-wash ?o
      - achieve-goals
  # an object on another that the goal does not want there comes off first (on the Sussman
  # anomaly this is what keeps the methods from the naive plan)
  - name: clear-misplaced
    task: achieve-goals
    vars:
      - ?x - movable
      - ?y - movable
    precondition:
      - on ?x ?y
      - not goal on ?x ?y
      - clear ?x
      - hand-empty
    subtasks:
      - get ?x
      - put-away ?x
      - achieve-goals
  - name: surface-goal
    task: achieve-goals
    vars:
      - ?o - movable
      - ?s - surface
    precondition:
      - goal on ?o ?s
      - not on ?o ?s
    subtasks:
      - move-to ?o ?s
      - achieve-goals
  - name: stack-goal
    task: achieve-goals
    vars:
      - ?o - movable
      - ?u - movable
    precondition:
      - goal on ?o ?u
      - not on ?o ?u
      # towers are built from the bottom: ?u's own goal, if it has one, holds already
      - forall:
          - ?z - thing
        holds:
          imply:
            - goal on ?u ?z
            - on ?u ?z
    subtasks:
      - stack-on ?o ?u
      - achieve-goals
  - name: put-down-last
    task: achieve-goals
    vars:
      - ?o - movable
      - ?s - surface
    precondition:
      - holding ?o
      - not cannot-place ?o ?s
    subtasks:
      - place ?o ?s
      - achieve-goals
  - name: goals-done
    task: achieve-goals
    subtasks: []

  # -- pouring --
  - name: pour-held
    task: do-pour ?from ?to
    precondition:
      - holding ?from
    subtasks:
      - pour ?from ?to
  - name: pour-after-grasp
    task: do-pour ?from ?to
    subtasks:
      - get ?from
      - pour ?from ?to

  # -- washing: "clean" is put the object in a washer, let it run, take it out later --
  - name: wash-where-it-stands
    task: do-wash ?o
    vars:
      - ?w - surface
    precondition:
      - washer ?w
      - on ?o ?w
      - hand-empty
    subtasks:
      - wash ?o ?w
  - name: wash-in-washer
    task: do-wash ?o
    vars:
      - ?w - surface
    precondition:
      - washer ?w
      - not full ?w
    subtasks:
      - move-to ?o ?w
      - wash ?o ?w

  # -- moving an object onto a surface or onto another object --
  - name: place-held
    task: move-to ?o ?s
    precondition:
      - holding ?o
    subtasks:
      - place ?o ?s
  - name: place-after-grasp
    task: move-to ?o ?s
    subtasks:
      - get ?o
      - place ?o ?s
  - name: stack-held
    task: stack-on ?o ?u
    precondition:
      - holding ?o
    subtasks:
      - stack ?o ?u
  - name: stack-after-grasp
    task: stack-on ?o ?u
    subtasks:
      - get ?o
      - stack ?o ?u

  # -- getting an object into the hand --
  - name: already-held
    task: get ?o
    precondition:
      - holding ?o
    subtasks: []
  - name: free-the-hand
    task: get ?o
    vars:
      - ?h - movable
    precondition:
      - holding ?h
    subtasks:
      - put-away ?h
      - get ?o
  - name: move-obstruction
    task: get ?o
    vars:
      - ?b - movable
    precondition:
      - obstructs ?b ?o
    subtasks:
      - get ?b
      - put-away ?b
      - get ?o
  - name: uncover
    task: get ?o
    vars:
      - ?x - movable
    precondition:
      - on ?x ?o
    subtasks:
      - get ?x
      - put-away ?x
      - get ?o
  - name: pick-from-surface
    task: get ?o
    vars:
      - ?s - surface
    precondition:
      - on ?o ?s
      - clear ?o
      - hand-empty
    subtasks:
      - pick ?o ?s
  - name: unstack-from-object
    task: get ?o
    vars:
      - ?u - movable
    precondition:
      - on ?o ?u
      - clear ?o
      - hand-empty
    subtasks:
      - unstack ?o ?u

  # -- putting a held object somewhere it is not in the way --
  - name: put-away-on-surface
    task: put-away ?o
    vars:
      - ?s - surface
    precondition:
      - holding ?o
      - not cannot-place ?o ?s
    subtasks:
      - place ?o ?s
