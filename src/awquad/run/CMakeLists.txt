# awquad::run -- the run layer: the cases of a scenario selected, checked against the memory
# and disk budgets and run in parallel, and their outputs committed as one set (the one path of
# the CLI's paper/run/compare and the Python module's runs; docs/architecture.md).
awquad_add_library(run SOURCES cases.cpp memory_plan.cpp outputs.cpp DEPS awquad::report TBB::tbb)
