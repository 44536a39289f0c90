/* fuzz_support.h — what the fuzzing harnesses of tests/fuzz/ share.
 *
 * In: the project's data directory (TIMPANIST_DATA in the environment, or
 * TP_FUZZ_DATA_DIR compiled in) and a scratch directory (TP_FUZZ_WORK_DIR).
 * Out: the shipped gesture database and its performer names, loaded once per
 * process, and tp_fuzz_require, which aborts (a finding for libFuzzer and for
 * the replay) when a property of the code under test does not hold.
 */
#ifndef TP_FUZZ_SUPPORT_H
#define TP_FUZZ_SUPPORT_H

#include <stddef.h>
#include <stdint.h>

#include "gesture_db.h"
#include "score.h"

/* The entry points every harness defines (libFuzzer's names). */
int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The data directory the harnesses read. */
const char *tp_fuzz_data_dir(void);

/* The scratch directory (made when missing) the harnesses may write in. */
const char *tp_fuzz_work_dir(void);

/* data/gestures, loaded on the first call; aborts when it cannot be. */
const struct tp_gesture_db *tp_fuzz_gesture_db(void);

/* The database's performers, as the score parser takes them. */
const struct tp_performer_names *tp_fuzz_performers(void);

/* A copy of data[0..size) with a NUL after it (free it). */
char *tp_fuzz_text(const uint8_t *data, size_t size);

/* Aborts with the message when ok is 0. */
void tp_fuzz_require(int ok, const char *what);

#endif
