bblib_add_test(NAME report_test SOURCES plots_test.cc LIBS bblib_report)
