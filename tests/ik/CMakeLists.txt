tarsus_test(tarsus-ik-tests
  SOURCES chain_test.cpp fabrik_test.cpp two_bone_test.cpp
  LIBS tarsus::ik)
