# A second assembly for `mgc simulate` (seed 001, Sections V–VI): two bars joined at their end holes by
# one screw, an L. Connection symbols as in grammars/assembly.mg: "1.i-0→0.k-ℓ" puts screw i into bar k at
# hole ℓ (type 1 = screw, 0 = bar).
#
#   mgc check    grammars/l_shape.mg
#   mgc verify   grammars/l_shape.mg
#   mgc simulate grammars/l_shape.mg      # the pick-and-place grammar is the shipped one of assembly.mg

domain l_shape

# The demonstration: screw 0 into bar 0's end hole 0, then bar 1's end hole 0 onto the same screw.
automaton l_shape strings
  ["1.0-0→0.0-0", "1.0-0→0.1-0"]

# A specification: the screw goes into a bar before the second bar is put on it.
automaton screw_first regex
  "1.0-0→0.0-0" ("1.0-0→0.1-0")*

check l_shape within screw_first
