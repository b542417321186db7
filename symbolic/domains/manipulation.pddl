; The manipulation domain of the TAMP pipeline: one arm picks, places, stacks and pours.
;
; Objects are movables (what the arm can grasp; containers hold liquid) and surfaces (tables,
; trays). The pipeline derives (on ...), (clear ...), (hand-empty), (filled ...) from the scene.
; Geometric feedback comes back as facts:
;   (obstructs ?b ?o)          b is in the way of grasping o now; moving b away clears it
;   (obstructs-from ?b ?s ?o)  b, whenever it stands on region s, is in the way of grasping o:
;                              putting b back on s makes (obstructs b o) true again
;   (occupies ?b ?s)           b, whenever it stands on s, leaves no room on s (s is full)
;   (blocked ?o)               o cannot be grasped at all
;   (cannot-place ?o ?s)       o cannot be put on s (out of reach, too large)
; Derived from geometry with the rest of the start state:
;   (fits-on ?o ?u)            o's footprint is no larger than u's top: o may be stacked on u
;   (exclusive ?s)             at most one object stands directly on s (a peg, a slot)
;   (washer ?s)                s washes what stands on it: (wash ?o ?s) makes (clean ?o)
;   (full ?s)                  no room on s: an object stands on exclusive s, or one that
;                              occupies it (kept up to date by pick and place)
; A region is a surface that is part of another (part-of region table): an object placed in
; the region is on the table too, and a pick takes it off everything it stood on.
(define (domain manipulation)
  (:requirements :strips :typing :negative-preconditions :equality
                 :existential-preconditions :universal-preconditions :conditional-effects)
  (:types movable surface - thing
          container - movable)
  (:predicates
    (on ?o - movable ?s - thing)
    (clear ?o - movable)
    (holding ?o - movable)
    (hand-empty)
    (stackable ?o - movable)
    (filled ?c - container)
    (poured ?from - container ?to - container)
    (obstructs ?b - movable ?o - movable)
    (blocked ?o - movable)
    (cannot-place ?o - movable ?s - thing)
    (obstructs-from ?b - movable ?s - thing ?o - movable)
    (occupies ?b - movable ?s - thing)
    (fits-on ?o - movable ?u - movable)
    (exclusive ?s - surface)
    (full ?s - thing)
    (washer ?s - surface)
    (clean ?o - movable)
    (part-of ?r - surface ?s - surface))

  (:action pick
    :parameters (?o - movable ?s - surface)
    :precondition (and (hand-empty) (on ?o ?s) (clear ?o) (not (blocked ?o))
                       (forall (?b - movable) (not (obstructs ?b ?o))))
    :effect (and (holding ?o) (not (on ?o ?s)) (not (hand-empty))
                 (forall (?x - thing) (when (on ?o ?x) (not (on ?o ?x))))
                 (forall (?x - thing) (when (and (on ?o ?x) (exclusive ?x)) (not (full ?x))))
                 (forall (?x - thing) (when (and (on ?o ?x) (occupies ?o ?x)) (not (full ?x))))
                 (forall (?x - movable) (when (obstructs ?o ?x) (not (obstructs ?o ?x))))))

  (:action place
    :parameters (?o - movable ?s - surface)
    :precondition (and (holding ?o) (not (cannot-place ?o ?s)) (not (full ?s)))
    :effect (and (on ?o ?s) (hand-empty) (not (holding ?o))
                 (forall (?p - surface) (when (part-of ?s ?p) (on ?o ?p)))
                 (when (exclusive ?s) (full ?s))
                 (when (occupies ?o ?s) (full ?s))
                 (forall (?x - movable) (when (obstructs-from ?o ?s ?x) (obstructs ?o ?x)))))

  (:action unstack
    :parameters (?o - movable ?u - movable)
    :precondition (and (hand-empty) (on ?o ?u) (clear ?o) (not (blocked ?o))
                       (forall (?b - movable) (not (obstructs ?b ?o))))
    :effect (and (holding ?o) (clear ?u) (not (on ?o ?u)) (not (hand-empty))
                 (forall (?x - movable) (when (obstructs ?o ?x) (not (obstructs ?o ?x))))))

  (:action stack
    :parameters (?o - movable ?u - movable)
    :precondition (and (holding ?o) (clear ?u) (stackable ?u) (fits-on ?o ?u) (not (= ?o ?u))
                       (not (cannot-place ?o ?u)))
    :effect (and (on ?o ?u) (hand-empty) (not (holding ?o)) (not (clear ?u))))

  (:action pour
    :parameters (?from - container ?to - container)
    :precondition (and (holding ?from) (filled ?from) (not (filled ?to)) (not (= ?from ?to))
                       (clear ?to) (exists (?s - surface) (on ?to ?s)))
    :effect (and (poured ?from ?to) (filled ?to) (not (filled ?from))))

  (:action wash
    :parameters (?o - movable ?s - surface)
    :precondition (and (washer ?s) (on ?o ?s) (hand-empty))
    :effect (clean ?o)))
