// How an error ends a command, in one process or on MPI ranks (README, "Exit status"): its
// status (bad input 2, unstable 3, output 4, out of memory 5, internal 3) and its one line.
//   - An error every rank meets alike (the same input, the same reduced values, or an
//     agreement: agree()) is said once, by the lowest rank that met it, and every rank returns
//     its status.
//   - An error one rank meets alone, while the others may be in a collective call, ends the job:
//     that rank says it, naming itself if it is not rank 0, and MPI_Abort ends every rank with
//     the status. No collective call is made on the way.
// A checkpoint is a temporary file renamed into place: every one written before an error stays.
#pragma once
#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>

#include "solver/ranks/slabs.hpp"
#include "solver/scene/scene.hpp"
#include "solver/store/plane_store.hpp"

namespace ff {

enum exit_code {
  exit_ok = 0,
  exit_bad_input = 2,
  exit_unstable = 3,
  exit_output = 4,
  exit_out_of_memory = 5
};

// An error every rank returns with (agree()): the status and message of the lowest rank that
// met one; `speaker`: this rank is that one (it says it, the others say nothing).
struct agreed_error : std::runtime_error {
  int status;
  bool speaker;
  agreed_error(int st, const std::string& message, bool says)
      : std::runtime_error(message), status(st), speaker(says) {}
};

// status != 0: this rank met an error (message: its line without "fiberflow: "). If any rank did,
// every rank throws agreed_error with the lowest such rank's status and message. A collective
// call under MPI (one process: throws when status != 0).
void agree(slabs* w, int status, const std::string& message);

// The status of an error and its line without "fiberflow: " ("error: ...", "unstable: ...").
int error_status(const std::exception& e, std::string& line);

// "fiberflow: LINE" on stderr, the rank named if it is not rank 0 (under MPI).
void say_error(const std::string& line);

// body(), whose errors are every rank's at once (body makes no collective call): the ranks
// agree() on its outcome, and if any failed every rank throws the agreed_error.
// One process: body's own error, as it was thrown.
template <class F>
void all_or_none(F&& body) {
  int status = 0;
  std::string line;
  std::exception_ptr error;
  try {
    body();
  } catch (const std::exception& e) {
    status = error_status(e, line), error = std::current_exception();
  }
  slabs* w = slabs::world();
  if (!w || w->size() < 2) {
    if (error) std::rethrow_exception(error);
    return;
  }
  agree(w, error ? status : 0, line);
}

// body(), whose errors may be this rank's alone: said, and under MPI the job ends with the
// error's status (MPI_Abort); an agreed_error is every rank's (said by its speaker).
template <class F>
int on_this_rank(F&& body, std::string* said = nullptr) {
  try {
    return body();
  } catch (const agreed_error& e) {
    if (e.speaker) say_error(e.what());
    if (said) *said = e.what();
    return e.status;
  } catch (const std::exception& e) {
    std::string line;
    const int status = error_status(e, line);
    say_error(line);
    if (said) *said = line;
    slabs::abort(status);
    return status;
  }
}

// body() (returning a status) as all_or_none, its error said once; said: the error's line, on
// every rank.
template <class F>
int on_every_rank(F&& body, std::string* said = nullptr) {
  int status = 0;
  return on_this_rank(
      [&] {
        all_or_none([&] { status = body(); });
        return status;
      },
      said);
}

}  // namespace ff
