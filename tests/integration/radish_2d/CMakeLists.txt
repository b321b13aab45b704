# The relative displacement metric on the shared Radish corrected logs (CARMEN reader + evaluation).
cairn_add_gtest(radish_relations_test SOURCES radish_relations_test.cc LIBS cairn_drivers cairn_mapping
                LABELS integration)
