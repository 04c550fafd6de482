# A square for `mgc simulate` (seed 001, Sections V–VI): four bars joined at their end holes by four
# screws, a closed loop like Fig. 8's triangle with one more side. Connection symbols as in
# grammars/assembly.mg: "1.i-0→0.k-ℓ" puts screw i into bar k at hole ℓ (type 1 = screw, 0 = bar; hole 0
# is a bar's end at negative local x, 1 the other end, 2 the centre).
#
#   mgc check    grammars/square.mg
#   mgc verify   grammars/square.mg
#   mgc simulate grammars/square.mg      # the pick-and-place grammar is the shipped one of assembly.mg

domain square

# The demonstration: around the loop, each screw into the end of one bar and then the start of the next;
# the last screw closes the loop at bar 0's other end.
automaton square strings
  ["1.0-0→0.0-0", "1.0-0→0.1-0", "1.1-0→0.1-1", "1.1-0→0.2-0", "1.2-0→0.2-1", "1.2-0→0.3-0",
  "1.3-0→0.3-1", "1.3-0→0.0-1"]

# A specification: the loop is closed last, at bar 0's hole 1.
automaton closed_last regex
  "1.0-0→0.0-0" ("1.0-0→0.1-0" | "1.1-0→0.1-1" | "1.1-0→0.2-0" | "1.2-0→0.2-1" | "1.2-0→0.3-0" | "1.3-0→0.3-1")*
  "1.3-0→0.0-1"

check square within closed_last
