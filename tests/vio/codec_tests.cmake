# Tests of the codec and the geodesy (included from tests/vio/CMakeLists.txt).
hitch_add_test(test_vio_codec test_codec.cpp test_e2e.cpp)
target_link_libraries(test_vio_codec PRIVATE hitch::vio)

hitch_add_test(test_vio_geodesy test_geodesy.cpp)
target_link_libraries(test_vio_geodesy PRIVATE hitch::vio)

# The independent cross-check: frames from our encoder, decoded by canmatrix with
# deploy/hitch.dbc through tests/vio/dbc_decode.py (python3-canmatrix, /usr/bin/python3).
hitch_add_test(test_vio_dbc test_dbc.cpp)
target_link_libraries(test_vio_dbc PRIVATE hitch::vio nlohmann_json::nlohmann_json)
target_compile_definitions(
  test_vio_dbc PRIVATE HITCH_PYTHON3="/usr/bin/python3"
                       HITCH_DBC_FILE="${PROJECT_SOURCE_DIR}/deploy/hitch.dbc"
                       HITCH_DBC_DECODE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode.py")

# Interposes malloc to count allocations on the real-time path (must be zero).
hitch_add_test(test_vio_codec_no_allocation test_codec_no_allocation.cpp)
target_link_libraries(test_vio_codec_no_allocation PRIVATE hitch::vio)
