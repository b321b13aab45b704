# 2D SLAM on the smallest shared Radish log, in lockstep (reproducible), with error bounds.
cairn_add_gtest(map_2d_radish_test SOURCES map_2d_radish_test.cc LIBS cairn_drivers cairn_mapping LABELS integration)
# Save / load / localise on the first 200 scans of aces.
cairn_add_gtest(map_2d_state_radish_test SOURCES map_2d_state_radish_test.cc LIBS cairn_drivers cairn_mapping
                LABELS integration)
