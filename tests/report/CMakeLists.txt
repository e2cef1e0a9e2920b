bblib_add_test(NAME report_test SOURCES plots_test.cc stats_text_test.cc LIBS bblib_report)
