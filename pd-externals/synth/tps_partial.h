/* tps_partial.h — the frequency of one partial of a sound: the peak of its
 * Hann-windowed spectrum near a guess. The sampler measures the pitch of
 * each recorded stroke with it when a set is loaded (the (1,1) partial, the
 * pitch heard, which a recording's name only approximates), and the tests
 * measure the pitch of what the units and the renderer play.
 *
 * In: float samples, their rate, a guess and a relative band around it.
 * Out: the partial's frequency in Hz, or -1 when there is none in the band.
 * Not for the audio thread: it allocates a window and costs a few DFTs.
 */
#ifndef TPS_PARTIAL_H
#define TPS_PARTIAL_H

#ifdef __cplusplus
extern "C" {
#endif

/* The frequency, Hz, of the largest magnitude of the Hann-windowed DFT of
 * samples[0..frames) between guess_hz (1 - band) and guess_hz (1 + band)
 * (band 0.001..0.5), searched on a grid of half the DFT's bin (the Hann
 * window's main lobe is four bins wide) and refined between the grid's
 * neighbours (golden section). -1 when the largest lies on an edge of the
 * band (the spectrum only rises towards a partial outside it) or is not the
 * top of a lobe within three bins (a side lobe of a partial outside the
 * band), when the band is narrower than four bins (the samples are too
 * short to tell a partial there) or on bad arguments. */
double tps_partial_hz(const float *samples, long frames, double rate_hz, double guess_hz,
                      double band);

/* |DFT| of samples[0..frames), Hann-windowed, at freq_hz: the spectrum
 * tps_partial_hz searches (window may be NULL, or hold the frames' window). */
double tps_partial_magnitude(const float *samples, const double *window, long frames,
                             double rate_hz, double freq_hz);

#ifdef __cplusplus
}
#endif

#endif
