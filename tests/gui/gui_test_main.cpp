// GoogleTest main with a QApplication. The platform is fixed per executable (offscreen for the
// widget tests, xcb under xvfb-run for Qt3D) unless QT_QPA_PLATFORM says otherwise.
#include <gtest/gtest.h>

#include <QApplication>

#include <cstring>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i)
    if (std::strstr(argv[i], "gtest_list_tests")) return RUN_ALL_TESTS();  // discovery: no display
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", VGT_GUI_PLATFORM);
  QApplication app(argc, argv);
  QApplication::setOrganizationName("vgt-tests");  // never touch the operator's saved layout
  QApplication::setApplicationName("vgt-console-tests");
  return RUN_ALL_TESTS();
}
