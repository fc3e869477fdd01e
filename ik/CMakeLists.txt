find_package(Eigen3 3.3 REQUIRED NO_MODULE)

tarsus_library(ik SOURCES
  src/chain.cpp
  src/fabrik.cpp
  src/two_bone.cpp
)
target_link_libraries(tarsus_ik PUBLIC tarsus::core glm::glm PRIVATE Eigen3::Eigen)
