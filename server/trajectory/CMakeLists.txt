# hitch::trajectory: import and validation of uploaded reference paths (JSON segments, JSON
# points, CSV, GeoJSON LineString) into control::Path, with problems that name the point or
# segment, and the canonical JSON text that the store hashes. No HTTP and no SQLite here.
add_library(hitch_trajectory STATIC)
add_library(hitch::trajectory ALIAS hitch_trajectory)
target_sources(
  hitch_trajectory
  PRIVATE src/problems.cpp src/bounded_json.cpp src/json_values.cpp src/json_formats.cpp
          src/geojson_format.cpp src/csv_format.cpp src/geometry_checks.cpp src/vertex_turns.cpp
          src/shape_fit.cpp src/canonical.cpp src/export.cpp src/detect_format.cpp src/import.cpp)
target_compile_features(hitch_trajectory PUBLIC cxx_std_20)
target_include_directories(hitch_trajectory
                           PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# control::Path and vio::GeodeticPoint appear in the public headers; nlohmann stays private.
target_link_libraries(hitch_trajectory PUBLIC hitch::control hitch::vio
                                       PRIVATE nlohmann_json::nlohmann_json hitch::warnings)
