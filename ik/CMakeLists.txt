find_package(Eigen3 3.3 REQUIRED NO_MODULE)

tarsus_library(ik SOURCES
  src/analytic.cpp
  src/ccd.cpp
  src/chain.cpp
  src/fabrik.cpp
  src/gradient.cpp
  src/jacobian.cpp
  src/scenes.cpp
  src/tree.cpp
  src/two_bone.cpp
)
target_link_libraries(tarsus_ik PUBLIC tarsus::core glm::glm PRIVATE Eigen3::Eigen)
