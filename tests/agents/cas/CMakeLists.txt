marca_add_gtest(marca_cas_skb_test SOURCES skb_test.cpp selector_test.cpp journal_test.cpp LIBS marca::cas)
marca_add_gtest(marca_cas_table1_test SOURCES table1_test.cpp LIBS marca::cas)
marca_add_gtest(marca_cas_agent_test SOURCES agent_test.cpp robustness_test.cpp ontology_test.cpp LIBS marca::cas)
# Its own executable: it replaces global operator new.
marca_add_gtest(marca_cas_alloc_test SOURCES alloc_test.cpp LIBS marca::cas)
