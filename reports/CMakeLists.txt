# reports/: the HTML QA report and the nightly summary page.
add_library(hm_reports STATIC batch.cpp html.cpp plots.cpp report.cpp sections.cpp
            sections_maps.cpp)
target_include_directories(hm_reports SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(hm_reports PUBLIC hm_common PRIVATE hm_warnings ${OpenCV_LIBS})
