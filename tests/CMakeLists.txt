# Test suites. (Minimal on branch sim; the lead owns this file.)
add_subdirectory(unit/sim)
