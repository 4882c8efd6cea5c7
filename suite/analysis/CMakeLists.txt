# Floor analysis: numbers from results, without files (steady-state cut and
# blocking errors, the constitutive fit, convergence orders, Q6, shear bands,
# the accuracy studies that run the harness).
add_library(shearbench_analysis accuracy_study.cpp constitutive_fit.cpp convergence.cpp friction_law.cpp order_parameter.cpp
                                shear_accuracy.cpp shear_band.cpp statistics.cpp)
target_include_directories(shearbench_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shearbench_analysis PUBLIC shearbench_harness PRIVATE shearbench_options)
