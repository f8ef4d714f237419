# afeis interpreter --config deploy/config/interpreter.yaml
# Paths are relative to the project root. Every key is optional except
# keymaps (here or --keymaps); flags on the command line win.
id: interpreter              # interpreter_id; program ids are "<id>/<n>"
keymaps: keymaps/paper       # the keymap set the diver signs with
vocabulary: keymaps/vocabulary.txt   # checked against the keymaps at start
# state_dir: /var/lib/afeis  # the signal journal (default $AFEIS_STATE_DIR,
                             # else ~/.local/state/afeis)
timeout_s: 30                # drop a half-signed statement after this quiet [s]
merge_ms: 500                # the same gesture from a second camera within this is one signal
read_back: false             # a finished statement runs only after the keymap's CONFIRM gesture
                             # (keymaps/field: ok); the diver reads it back from interpreter/state
                             # (pending, expected_kinds [CONFIRM]); docs/confirmation.md
# sources: [camera-1]        # recognizers listened to (default: all)
confirmation:                # docs/confirmation.md
  mode: edge                 # edge (ours) or window (the paper's)
  min_confidence: 0.5
  edge_window_ms: 400
  accept_support: 0.7
  release_support: 0.4
  min_frames: 3
  repeat_gap_ms: 0           # the same gesture again only after this gap [ms]; afeis trials runs 400
  window_ms: 1000            # window mode
  threshold: 0.5             # window mode
limits:
  max_commands: 10000        # commands in one expanded program
  max_steps: 1000000
  max_signals: 1000          # signals in one statement
  max_depth: 100             # loops and calls nested inside each other (1-1000)
# Several vehicles (docs/grammar.md, "Addressing vehicles"): the value of
# variable `variable` selects the target of each program: 0 or unset all,
# n the n-th vehicle of the list. The diver signs SET 9 , 2 END for sim-2.
# targets:
#   variable: 9
#   vehicles: [sim-1, sim-2]
