# marca::learning: learning Smart Selectors (Q-learning, SARSA, Double Q, UCB1)
# on the CAS, the Navigational reward, crash-safe table persistence.
add_library(marca_learning STATIC
  src/learner.cpp
  src/learners.cpp
  src/slot.cpp
  src/nav.cpp
  src/nav_reward.cpp
  src/persistence.cpp
)
add_library(marca::learning ALIAS marca_learning)
target_include_directories(marca_learning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(marca_learning PUBLIC marca::cas)
marca_defaults(marca_learning STRICT)
