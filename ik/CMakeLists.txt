find_package(Eigen3 3.3 REQUIRED NO_MODULE)

tarsus_library(ik SOURCES
  src/analytic.cpp
  src/ccd.cpp
  src/chain.cpp
  src/fabrik.cpp
  src/gradient.cpp
  src/jacobian.cpp
  src/leg.cpp
  src/leg_batch.cpp
  src/scenes.cpp
  src/tree.cpp
  src/two_bone.cpp
)
# Eigen is header-only and used only in src/: BUILD_INTERFACE keeps it out of the exported
# target, so programs linking an installed tarsus::ik need no Eigen.
target_link_libraries(tarsus_ik PUBLIC tarsus::core glm::glm PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>)
# The leg kernels and the two-bone closed form keep square roots as (vector) instructions:
# no errno from sqrt. Their vector values never cross a translation unit, so the AVX
# argument-passing ABI note (-Wpsabi) does not apply.
set_source_files_properties(src/leg.cpp src/leg_batch.cpp src/two_bone.cpp
                            PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-ffp-contract=off;-Wno-psabi")
