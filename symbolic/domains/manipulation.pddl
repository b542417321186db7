; The manipulation domain of the TAMP pipeline: one arm picks, places, stacks and pours.
;
; Objects are movables (what the arm can grasp; containers hold liquid) and surfaces (tables,
; trays). The pipeline derives (on ...), (clear ...), (hand-empty), (filled ...) from the scene.
; Geometric feedback comes back as facts:
;   (obstructs ?b ?o)       b is in the way of grasping o; moving b away clears it
;   (blocked ?o)            o cannot be grasped at all
;   (cannot-place ?o ?s)    o cannot be put on s (no room, out of reach)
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
    (part-of ?r - surface ?s - surface))

  (:action pick
    :parameters (?o - movable ?s - surface)
    :precondition (and (hand-empty) (on ?o ?s) (clear ?o) (not (blocked ?o))
                       (forall (?b - movable) (not (obstructs ?b ?o))))
    :effect (and (holding ?o) (not (on ?o ?s)) (not (hand-empty))
                 (forall (?x - thing) (when (on ?o ?x) (not (on ?o ?x))))
                 (forall (?x - movable) (when (obstructs ?o ?x) (not (obstructs ?o ?x))))))

  (:action place
    :parameters (?o - movable ?s - surface)
    :precondition (and (holding ?o) (not (cannot-place ?o ?s)))
    :effect (and (on ?o ?s) (hand-empty) (not (holding ?o))
                 (forall (?p - surface) (when (part-of ?s ?p) (on ?o ?p)))))

  (:action unstack
    :parameters (?o - movable ?u - movable)
    :precondition (and (hand-empty) (on ?o ?u) (clear ?o) (not (blocked ?o))
                       (forall (?b - movable) (not (obstructs ?b ?o))))
    :effect (and (holding ?o) (clear ?u) (not (on ?o ?u)) (not (hand-empty))
                 (forall (?x - movable) (when (obstructs ?o ?x) (not (obstructs ?o ?x))))))

  (:action stack
    :parameters (?o - movable ?u - movable)
    :precondition (and (holding ?o) (clear ?u) (stackable ?u) (not (= ?o ?u))
                       (not (cannot-place ?o ?u)))
    :effect (and (on ?o ?u) (hand-empty) (not (holding ?o)) (not (clear ?u))))

  (:action pour
    :parameters (?from - container ?to - container)
    :precondition (and (holding ?from) (filled ?from) (not (filled ?to)) (not (= ?from ?to))
                       (clear ?to) (exists (?s - surface) (on ?to ?s)))
    :effect (and (poured ?from ?to) (filled ?to) (not (filled ?from)))))
