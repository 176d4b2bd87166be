# Parameter sweeps (oneTBB), shard merging, gnuplot summary plots, `awquad bench` figures.
awquad_add_library(study SOURCES param.cpp sweep.cpp progress.cpp outputs.cpp merge.cpp bench.cpp row_journal.cpp stats.cpp course.cpp
  DEPS awquad::run TBB::tbb)
