tarsus_test(tarsus-ik-tests
  SOURCES
    alloc_test.cpp
    analytic_test.cpp
    ccd_test.cpp
    chain_test.cpp
    fabrik_test.cpp
    gradient_test.cpp
    jacobian_test.cpp
    tree_test.cpp
    two_bone_test.cpp
  LIBS tarsus::ik)
