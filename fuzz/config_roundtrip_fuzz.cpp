// The config target with the round-trip check: the YAML that ConfigNode::to_yaml emits (as in
// config.resolved.yaml) must parse back, and emit the same text again.
#define RECEDE_FUZZ_ROUND_TRIP 1
#include "config_fuzz.cpp"
