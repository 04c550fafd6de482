# A three-bar chain for `mgc simulate` (seed 001, Sections V–VI): bar 0 – screw – bar 1 – screw – bar 2, an
# open chain joined at the bars' end holes. Connection symbols as in grammars/assembly.mg: "1.i-0→0.k-ℓ"
# puts screw i into bar k at hole ℓ (type 1 = screw, 0 = bar; hole 0 is a bar's end at negative local x,
# 1 the other end, 2 the centre).
#
#   mgc check    grammars/chain.mg
#   mgc verify   grammars/chain.mg
#   mgc simulate grammars/chain.mg       # the pick-and-place grammar is the shipped one of assembly.mg

domain chain

# The demonstration: screw 0 joins bar 0's end hole 0 to bar 1's hole 0, screw 1 bar 1's other end to bar 2.
automaton chain strings
  ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-1", "1.1-0→0.2-0"]

# A specification: the chain grows from screw 0 in bar 0 and ends with bar 2 put on the last screw.
automaton grows_from_bar0 regex
  "1.0-0→0.0-0" ("1.0-0→0.1-0" | "1.1-0→0.1-1")* "1.1-0→0.2-0"

check chain within grows_from_bar0
