add_subdirectory(common)
add_subdirectory(ingest)
add_subdirectory(calibrate)
add_subdirectory(coarse)
