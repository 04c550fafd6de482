# Seed 001 ("Automated transfer of an assembly task from a human to a robot"): the demonstrated assembly
# of three screws and three bars as a language, and the Motion Grammars that perform it.
#
#   mgc check  grammars/assembly.mg
#   mgc verify grammars/assembly.mg
#
# A connection symbol "p.q-r→x.y-z" joins connection point r of object p.q to point z of object x.y
# (type 1 = screw, 0 = bar): "1.i-0→0.k-ℓ" puts screw i into bar k at location ℓ (Section IV.D).

domain assembly

# Fig. 8: the strings generated from the three demonstrations, one bracketed list each.
automaton fig8 strings
  ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.0-1", "1.2-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"]
  ["1.0-0→0.0-0", "1.1-0→0.0-1", "1.2-0→0.1-0", "1.0-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1"]
  ["1.0-0→0.0-0", "1.1-0→0.0-1", "1.0-0→0.1-0", "1.1-0→0.2-0", "1.2-0→0.1-1", "1.2-0→0.2-1"]

# The same demonstrations read from a file (one per line, quoted tokens), as `mgc learn` writes them.
automaton fig8_learned learned from "demos/fig8.txt"

# A specification: every assembly starts by putting screw 0 into bar 0 at location 0 and ends by putting
# screw 2 into bar 2 at location 1; in between, any of the other connections.
automaton first_and_last regex
  "1.0-0→0.0-0"
  ("1.0-0→0.1-0" | "1.1-0→0.0-1" | "1.2-0→0.1-1" | "1.1-0→0.2-0" | "1.2-0→0.1-0" | "1.0-0→0.1-1")*
  "1.2-0→0.2-1"

# Fig. 12: the trapezoidal velocity profile as a Syntax-Directed Definition. Tokens [t >= t_i] are time
# events; each production's rule computes the reference position x_r and velocity v_r while it is active.
# Corrected as in DESIGN.md (errata): the acceleration stages use the acceleration a_m, not the velocity v_m.
grammar trapezoid
  <T1> -> [t >= t0] {x_r = x_0 + 0.5*a_m*t^2; v_r = a_m*t} <T2> ;
  <T2> -> [t >= t1] {x_r = x_0 + 0.5*a_m*t1^2 + v_m*(t - t1); v_r = v_m} <T3> ;
  <T3> -> [t >= t2] {x_r = x_n - 0.5*a_m*(t_n - t)^2; v_r = v_m + a_m*(t2 - t)} <T4> ;
  <T4> -> [t >= t3] {x_r = x_n; v_r = 0} ;

# Fig. 13: the pick-and-place grammar for the LWA3 arm and its hand, as `mgc simulate` runs it. A connection
# symbol <o_i, c_j, o_k, c_l> places o_i if it is not yet placed, then o_k; a connection between two parts
# already in place (the last side of Fig. 8's triangle) is made by the placements themselves. Every part's
# planned pose comes from the whole connection graph (Section VI.B, corrected: dsl.assembly.plan_layout), so
# nothing is moved twice. Arguments are evaluated when their nonterminal is expanded: release(o) is computed
# after o has been grasped. Moves follow Fig. 12: {trapezoid(x_g)} sets its constants and restarts the clock t.
# The names (part, placed, grip, release, above, trapezoid, close, holding, open, released) are bound by the
# application (mgc/bindings.py), never evaluated as Python.
grammar pick_place
  <connect(o_i, c_j, o_k, c_l)> -> [not placed(o_i)] <P(o_i)> <connect(o_i, c_j, o_k, c_l)>
                                | [placed(o_i) and not placed(o_k)] <P(o_k)>
                                | [placed(o_i) and placed(o_k)] ;
  <P(o)>           -> <pick(o, grip(o))> <place(o, release(o))> ;
  <pick(o, x_o)>   -> <move(above(x_o))> <move(x_o)> <grasp(o)> <move(above(x_o))> ;
  <place(o, x_ws)> -> <move(above(x_ws))> <move(x_ws)> <ungrasp(o)> <move(above(x_ws))> ;
  <move(x_g)>      -> {trapezoid(x_g)} <T1> [|x - x_r| < eps] ;
  <grasp(o)>       -> {close(o)} [holding(o)] ;
  <ungrasp(o)>     -> {open(o)} [released(o)] ;
  <T1>             -> [t >= t0] {x_r = x_0 + 0.5*a_m*t^2; v_r = a_m*t} <T2> ;
  <T2>             -> [t >= t1] {x_r = x_0 + 0.5*a_m*t1^2 + v_m*(t - t1); v_r = v_m} <T3> ;
  <T3>             -> [t >= t2] {x_r = x_n - 0.5*a_m*(t_n - t)^2; v_r = v_m + a_m*(t2 - t)} <T4> ;
  <T4>             -> [t >= t3] {x_r = x_n; v_r = 0} ;

# Claims, evaluated by `mgc verify`.
check fig8 within first_and_last    # every demonstrated assembly meets the specification
check fig8 equivalent fig8_learned  # the file holds the same demonstrations as Fig. 8
check trapezoid ll1                 # the profile runs online, one token of lookahead
check pick_place ll1
