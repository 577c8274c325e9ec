marca_add_gtest(marca_learning_test
  SOURCES state_space_test.cpp learner_test.cpp nav_reward_test.cpp persistence_test.cpp
  LIBS marca::learning)
# Its own executable: it replaces global operator new.
marca_add_gtest(marca_learning_alloc_test SOURCES alloc_test.cpp LIBS marca::learning)
