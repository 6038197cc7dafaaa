# reports/: the HTML QA report and the nightly summary page.
add_library(hm_reports STATIC batch.cpp html.cpp report.cpp)
target_link_libraries(hm_reports PUBLIC hm_common PRIVATE hm_warnings)
