add_library(hm_stage_ingest STATIC checks.cpp reader_util.cpp session_reader.cpp
            station_reader.cpp ingest_stage.cpp mapped_clouds.cpp)
target_link_libraries(hm_stage_ingest PUBLIC hm_common PRIVATE hm_warnings OpenMP::OpenMP_CXX)
