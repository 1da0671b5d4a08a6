include(codec_tests.cmake)
include(transport_tests.cmake)
