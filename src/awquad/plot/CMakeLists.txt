# awquad::plot -- the plotting tools: the one gnuplot figure style and case palette of every
# figure (report, sweep plots, the video's frames), and running gnuplot and ffmpeg (no shell,
# time limit, reproducible PDFs). Files are written through awquad::io.
awquad_add_library(plot SOURCES style.cpp process.cpp DEPS awquad::io fmt::fmt)
