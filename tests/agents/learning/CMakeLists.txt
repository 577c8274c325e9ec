marca_add_gtest(marca_learning_test SOURCES state_space_test.cpp LIBS marca::learning)
