awquad_add_library(math SOURCES rotation.cpp error.cpp names.cpp params.cpp DEPS Eigen3::Eigen fmt::fmt)
