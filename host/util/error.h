// error.h — the exceptions of mflm; main maps them to exit codes (2 bad input, 1 the rest).
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace mflm {

// Bad input: a scene, a file or an option the user can fix. Exit code 2.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
// A command-line option that is wrong. Exit code 2.
struct UsageError : InputError {
    using InputError::InputError;
};
// The machine lacks something (no OpenCL device, unwritable output). Exit code 2.
struct EnvironmentError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
// The user stopped the run (SIGINT, SIGTERM) after its state was saved. Exit code 128 + the
// signal (130, 143).
struct Interrupted : std::runtime_error {
    using std::runtime_error::runtime_error;
};
// A broken invariant: a bug. Exit code 1.
struct InternalError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace mflm

// Checks an internal invariant and says what it saw.
#define MFLM_CHECK(cond, what)                                                            \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            std::ostringstream mflm_check_os_;                                            \
            mflm_check_os_ << __FILE__ << ":" << __LINE__ << ": check failed: " #cond " (" \
                           << what << ")";                                                \
            throw ::mflm::InternalError(mflm_check_os_.str());                            \
        }                                                                                 \
    } while (0)
