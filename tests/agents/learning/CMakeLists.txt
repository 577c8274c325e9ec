marca_add_gtest(marca_learning_test
  SOURCES state_space_test.cpp learner_test.cpp nav_reward_test.cpp persistence_test.cpp
          toy_nav_test.cpp
  LIBS marca::learning)
# Its own executable: it replaces global operator new.
marca_add_gtest(marca_learning_alloc_test SOURCES alloc_test.cpp LIBS marca::learning)
# A learner inside a real CasAgent, on the CAS tests' harness.
marca_add_gtest(marca_learning_cas_test SOURCES cas_integration_test.cpp LIBS marca::learning marca::cas)
target_include_directories(marca_learning_cas_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/agents/cas)
