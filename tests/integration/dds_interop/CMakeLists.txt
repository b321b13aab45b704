# DDS interop: cairnd (Cyclone) against a Fast DDS 2.9 peer built from the same IDL (standing in for a
# ROS 2 ground station on rmw_fastrtps) and against cairn-station. Every case runs inside its own network
# namespace with only lo, multicast on (tests/netns-run): DDS never touches the host's interfaces.

# Fast DDS types from cairn's IDL: one fastddsgen run per package into gen/<pkg>/msg (so the generated
# "<pkg>/msg/X.h" includes resolve); only each package's own stems are compiled (fastddsgen also
# re-emits included IDLs into the output folder, dds.md §1).
find_program(CAIRN_FASTDDSGEN fastddsgen REQUIRED)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(fast_packages
  "builtin_interfaces:Time"
  "std_msgs:Header"
  "geometry_msgs:Point,Quaternion,Vector3,Pose,PoseStamped,PoseWithCovariance,Twist,TwistWithCovariance,Transform,TransformStamped"
  "nav_msgs:Odometry,Path,MapMetaData,OccupancyGrid"
  "tf2_msgs:TFMessage"
  "sensor_msgs:PointField,PointCloud2,CompressedImage"
  "cairn_msgs:Status,Command,CommandAck")
set(fast_sources)
foreach(entry ${fast_packages})
  string(REPLACE ":" ";" parts "${entry}")
  string(REPLACE "," ";" parts "${parts}")
  list(GET parts 0 pkg)
  list(SUBLIST parts 1 -1 stems)
  set(idls)
  set(outputs)
  foreach(stem ${stems})
    list(APPEND idls ${CAIRN_IDL_DIR}/${pkg}/msg/${stem}.idl)
    list(APPEND outputs ${gen}/${pkg}/msg/${stem}.cxx ${gen}/${pkg}/msg/${stem}PubSubTypes.cxx)
  endforeach()
  file(GLOB_RECURSE all_idls CONFIGURE_DEPENDS ${CAIRN_IDL_DIR}/*.idl)
  add_custom_command(OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}/${pkg}/msg
    COMMAND ${CAIRN_FASTDDSGEN} -replace -cs -I ${CAIRN_IDL_DIR} -d ${gen}/${pkg}/msg ${idls}
    DEPENDS ${all_idls}
    WORKING_DIRECTORY ${CAIRN_IDL_DIR}
    COMMENT "fastddsgen ${pkg}")
  list(APPEND fast_sources ${outputs})
endforeach()
add_library(cairn_fastdds_types STATIC ${fast_sources})
target_include_directories(cairn_fastdds_types PUBLIC ${gen})
target_link_libraries(cairn_fastdds_types PUBLIC fastrtps fastcdr)

add_executable(fastdds_peer fastdds_peer.cc)
target_link_libraries(fastdds_peer PRIVATE cairn_fastdds_types cairn_core nlohmann_json::nlohmann_json)
cairn_target_defaults(fastdds_peer)

add_executable(dds_interop_test dds_interop_test.cc ${CMAKE_SOURCE_DIR}/tests/integration/daemon/process_runner.cc)
target_include_directories(dds_interop_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/integration/daemon)
# cairn_daemon / cairn_drivers: the camera test writes its recording with RawRecordingWriter.
target_link_libraries(dds_interop_test PRIVATE cairn_daemon cairn_drivers nlohmann_json::nlohmann_json GTest::gtest
  GTest::gtest_main)
target_compile_definitions(dds_interop_test PRIVATE
  CAIRN_SOURCE_DIR="${CMAKE_SOURCE_DIR}" CAIRN_BINARY_DIR="${CMAKE_BINARY_DIR}"
  CAIRN_SHARED_DATA_DIR="${CAIRN_SHARED_DATA_DIR}" FASTDDS_PEER="$<TARGET_FILE:fastdds_peer>")
if(CAIRN_BUILD_SIM)
  # The odometry topics need a recording with IMU, tracks and a moving lidar: a simulated course.
  target_compile_definitions(dds_interop_test PRIVATE CAIRN_SIM_BINARY="$<TARGET_FILE:cairn-sim>")
  add_dependencies(dds_interop_test cairn-sim)
endif()
cairn_target_defaults(dds_interop_test)
add_dependencies(dds_interop_test cairnd cairn cairn-station fastdds_peer)
set_target_properties(dds_interop_test PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_SOURCE_DIR}/tests/netns-run")
gtest_discover_tests(dds_interop_test DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "integration" TIMEOUT 120)
