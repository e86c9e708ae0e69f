#pragma once
// libspnav's functions, resolved at run time (QLibrary) instead of linked, so that the console
// starts, with buttons and keys, on a machine without libspnav; the package declares it in
// Depends all the same. Types and constants come from spnav.h.
//
// The library is libspnav.so.0, or the file $VGT_SPNAV_LIBRARY names (tests point it at a
// missing file).

#include <spnav.h>
#include <QString>

namespace vgt::gui {

struct SpnavApi {
  decltype(&spnav_open) open = nullptr;
  decltype(&spnav_close) close = nullptr;
  decltype(&spnav_fd) fd = nullptr;
  decltype(&spnav_poll_event) pollEvent = nullptr;
  decltype(&spnav_protocol) protocol = nullptr;
};

// Opens the library (never closed again: QLibrary leaves it loaded) and fills `api`; false,
// with the reason in `why`, when the library or one of the functions is missing. Each device
// loads it when it is made, so the environment variable is read then.
bool loadSpnavApi(SpnavApi& api, QString& why);

}  // namespace vgt::gui
