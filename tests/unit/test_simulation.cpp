/* The virtual percussionist end to end: planner, servos, body and drum on the
 * project's gesture database and scores (server/engine/simulation.h). Every test
 * prints the figures it measures (WARN) so that they appear in the log. */
#include <catch2/catch.hpp>

#include "allocation_count.hpp"
#include "fixtures.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <ode/ode.h>
#include <sstream>
#include <string>
#include <thread>
#include <map>
#include <vector>

extern "C" {
#include "planner.h"
#include "simulation.h"
}

namespace
{

struct score_file {
    tp_score score{};
    explicit score_file(const std::string &path)
    {
        tp_performer_names performers = shipped_performers();
        tp_error err;
        REQUIRE(tp_score_load(path.c_str(), &performers, &score, &err) == 0);
    }
    /* A score file played by another performer with another grip: the file's
     * text after `performer NAME` and `grip GRIP` lines. */
    score_file(const std::string &path, const char *performer, tp_grip grip)
    {
        std::ifstream in(path);
        REQUIRE(in);
        std::stringstream text;
        text << "performer " << performer << "\ngrip " << tp_grip_name(grip) << "\n"
             << in.rdbuf();
        tp_performer_names performers = shipped_performers();
        tp_error err;
        REQUIRE(tp_score_parse(text.str().c_str(), path.c_str(), &performers, &score, &err) ==
                0);
    }
    ~score_file()
    {
        tp_score_free(&score);
    }
};

/* A score parsed from text written by a test. */
struct score_text {
    tp_score score{};
    explicit score_text(const std::string &text)
    {
        tp_performer_names performers = shipped_performers();
        tp_error err;
        REQUIRE(tp_score_parse(text.c_str(), "test.score", &performers, &score, &err) == 0);
    }
    ~score_text()
    {
        tp_score_free(&score);
    }
};

struct run_result {
    std::vector<tp_event> events;
    std::vector<tp_impact> primaries; /* indexed by note; time_s < 0 when missing */
    std::vector<tp_impact> contacts;  /* every contact at its end */
    int watchdogs = 0;
    double range_m[TP_HAND_COUNT] = {0, 0};
};

tp_simulation *new_simulation(int lead_passes = 0,
                              unsigned hand_mask = (1u << TP_HAND_COUNT) - 1)
{
    tp_simulation_config config;
    tp_simulation_config_default(&config, &shipped_database());
    config.lead_passes = lead_passes;
    config.hand_mask = hand_mask;
    tp_error err;
    tp_simulation *sim = tp_simulation_new(&config, &err);
    REQUIRE(sim);
    return sim;
}

void take_events(tp_simulation *sim, run_result &r)
{
    tp_event event;
    while (tp_simulation_next_event(sim, &event)) {
        r.events.push_back(event);
        if (event.kind == TP_EVENT_WATCHDOG)
            r.watchdogs++;
        if (event.kind != TP_EVENT_CONTACT_END)
            continue;
        r.contacts.push_back(event.impact);
        int note = event.impact.note;
        if (event.impact.primary && note >= 0 && note < (int)r.primaries.size())
            r.primaries[note] = event.impact;
    }
}

/* Steps sim until until_s, taking its events into r; the primary contacts
 * of r so far. */
std::vector<tp_impact> step_until(tp_simulation *sim, double until_s, run_result &r)
{
    while (tp_simulation_time_s(sim) < until_s) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    std::vector<tp_impact> primaries;
    for (const tp_impact &c : r.contacts)
        if (c.primary)
            primaries.push_back(c);
    return primaries;
}

/* Plays a score from the simulation's present time to its end; tip ranges
 * are taken from the second note on. Impact times are returned relative to
 * the score's time 0. */
run_result play(tp_simulation *sim, const tp_score &score)
{
    run_result r;
    tp_impact none{};
    none.time_s = -1;
    r.primaries.assign(score.note_count, none);
    tp_error err;
    double offset_s = tp_simulation_time_s(sim);
    REQUIRE(tp_simulation_play_score(sim, &score, offset_s, &err) == 0);
    double end_s = tp_simulation_score_end_s(sim) + 0.2;
    double range_from_s = offset_s + (score.note_count > 1 ? score.notes[1].onset_s : 0.0);
    double range_to_s = offset_s + score.notes[score.note_count - 1].onset_s;
    double low[TP_HAND_COUNT] = {1e9, 1e9}, high[TP_HAND_COUNT] = {-1e9, -1e9};
    while (tp_simulation_time_s(sim) < end_s) {
        tp_simulation_step(sim);
        take_events(sim, r);
        double tips[TP_HAND_COUNT][3];
        tp_simulation_tips(sim, tips[TP_LEFT], tips[TP_RIGHT]);
        double now_s = tp_simulation_time_s(sim);
        if (now_s >= range_from_s && now_s <= range_to_s)
            for (int h = 0; h < TP_HAND_COUNT; h++) {
                low[h] = std::min(low[h], tips[h][2]);
                high[h] = std::max(high[h], tips[h][2]);
            }
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        r.range_m[h] = high[h] > low[h] ? high[h] - low[h] : 0.0;
    for (tp_event &e : r.events)
        e.impact.time_s -= offset_s;
    for (tp_impact &c : r.contacts)
        c.time_s -= offset_s;
    for (tp_impact &p : r.primaries)
        if (p.time_s >= 0)
            p.time_s -= offset_s;
    return r;
}

/* Two contacts alike in every physical feature (not their drum or pitch). */
void check_same_contact(const tp_impact &x, const tp_impact &y)
{
    CHECK(x.time_s == y.time_s);
    CHECK(x.note == y.note);
    CHECK(x.primary == y.primary);
    CHECK(x.x_m == y.x_m);
    CHECK(x.y_m == y.y_m);
    CHECK(x.velocity_mps == y.velocity_mps);
    CHECK(x.force_n == y.force_n);
    CHECK(x.contact_ms == y.contact_ms);
    CHECK(x.impulse_ns == y.impulse_ns);
}

run_result play_file(const std::string &path)
{
    score_file file(path);
    tp_simulation *sim = new_simulation();
    run_result r = play(sim, file.score);
    tp_simulation_free(sim);
    return r;
}

double mean(const std::vector<double> &v)
{
    double sum = 0;
    for (double x : v)
        sum += x;
    return v.empty() ? 0.0 : sum / v.size();
}

double coefficient_of_variation(const std::vector<double> &v)
{
    double m = mean(v), sum = 0;
    for (double x : v)
        sum += (x - m) * (x - m);
    return v.size() > 1 ? std::sqrt(sum / (v.size() - 1)) / m : 0.0;
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

} // namespace

/* RMS and largest error of the primary impacts against the onsets, s. */
static void onset_errors(const tp_score &score, const run_result &r, double *rms, double *worst)
{
    double sum_sq = 0;
    *worst = 0;
    for (int n = 0; n < score.note_count; n++) {
        INFO("note " << n);
        REQUIRE(r.primaries[n].time_s >= 0);
        CHECK(r.primaries[n].hand == score.notes[n].hand);
        double error = r.primaries[n].time_s - score.notes[n].onset_s;
        sum_sq += error * error;
        *worst = std::max(*worst, std::fabs(error));
    }
    *rms = std::sqrt(sum_sq / score.note_count);
}

TEST_CASE("primary impacts land on the scored onsets through tempo ramps, rests and both hands")
{
    score_file file("data/scores/timing.score");
    for (int passes : {0, 1}) {
        tp_simulation *sim = new_simulation(passes);
        run_result r = play(sim, file.score);
        double rms, worst;
        onset_errors(file.score, r, &rms, &worst);
        WARN("timing.score, leads from the plan + "
             << passes << " simulated pass(es): " << file.score.note_count
             << " notes, onset error RMS " << 1000 * rms << " ms, max " << 1000 * worst
             << " ms");
        CHECK(rms <= (passes ? 0.0002 : 0.001));
        CHECK(worst <= (passes ? 0.0005 : 0.002));
        CHECK(r.watchdogs == 0);
        tp_simulation_free(sim);
    }
}

/* Calls visit(performer name, grip) for every performer of the shipped
 * database with either grip. */
template <typename Visit>
void for_each_player(Visit visit)
{
    const tp_gesture_db &db = shipped_database();
    for (int p = 0; p < db.performer_count; p++)
        for (int g = 0; g < TP_GRIP_COUNT; g++)
            visit(db.performers[p].name, (tp_grip)g);
}

TEST_CASE("a set plays its drum in front of the player as the one drum: the same contacts, "
          "with that drum's place and pitch")
{
    /* each hand's first note names drum 2 (a hand's first note without one
     * plays drum 1); on the one drum there is only drum 1 */
    const std::string notes =
        "R staccato rim pp\nL tenuto centre\nR vertical_accent one_third ff\n";
    score_text one("tempo 100\nR legato one_third\nL accent one_third f\n" + notes);
    tp_simulation *sim = new_simulation();
    run_result alone = play(sim, one.score);
    tp_simulation_free(sim);
    REQUIRE(alone.contacts.size() >= 5);
    for (const tp_impact &c : alone.contacts) {
        CHECK(c.drum == 1);
        CHECK(c.pitch_hz == 150.0);
    }
    for (const char *setup : {"american", "german"}) {
        score_text three(std::string("drums 29:F2 26:A2 23:D3\nsetup ") + setup +
                         "\ntempo 100\nR legato one_third @2\nL accent one_third f @2\n" +
                         notes);
        sim = new_simulation();
        run_result in_set = play(sim, three.score);
        tp_simulation_free(sim);
        INFO(setup);
        REQUIRE(in_set.contacts.size() == alone.contacts.size());
        for (size_t i = 0; i < alone.contacts.size(); i++) {
            const tp_impact &a = alone.contacts[i], &b = in_set.contacts[i];
            check_same_contact(a, b);
            CHECK(b.drum == 2);
            CHECK(b.pitch_hz == Approx(110.0));
            CHECK(b.drum_x_m == 0.0);
            CHECK(b.drum_y_m == 0.0);
        }
        CHECK(in_set.watchdogs == 0);
    }
}

TEST_CASE("every performer with either grip lands on the onsets: RMS within 2 ms, max 5 ms")
{
    for_each_player([](const char *who, tp_grip grip) {
        score_file file("data/scores/timing.score", who, grip);
        tp_simulation *sim = new_simulation();
        run_result r = play(sim, file.score);
        double rms, worst;
        INFO(who << " " << tp_grip_name(grip));
        onset_errors(file.score, r, &rms, &worst);
        WARN("timing.score, " << who << " " << tp_grip_name(grip) << ": onset error RMS "
                              << 1000 * rms << " ms, max " << 1000 * worst << " ms");
        CHECK(rms <= 0.002);
        CHECK(worst <= 0.005);
        CHECK(r.watchdogs == 0);
        tp_simulation_free(sim);
    });
}

TEST_CASE("primary impacts land within 0.05 of the scored radius for every performer and grip")
{
    const tp_gesture_db &db = shipped_database();
    for (int p = 0; p < db.performer_count; p++)
        for (int g = 0; g < TP_GRIP_COUNT; g++) {
            const char *who = db.performers[p].name;
            score_file file("data/scores/impact-map.score", who, (tp_grip)g);
            tp_simulation *sim = new_simulation();
            run_result r = play(sim, file.score);
            double worst = 0;
            for (int n = 0; n < file.score.note_count; n++) {
                INFO(who << " " << tp_grip_name((tp_grip)g) << " note " << n);
                REQUIRE(r.primaries[n].time_s >= 0);
                const tp_impact &hit = r.primaries[n];
                double wanted = tp_location_radius(file.score.notes[n].location);
                worst = std::max(worst, std::fabs(hit.r - wanted));
                CHECK(std::fabs(hit.r - wanted) <= 0.05);
                CHECK(std::fabs(std::hypot(hit.x_m, hit.y_m) / 0.33 - hit.r) < 1e-9);
                CHECK(hit.theta_rad == Approx(std::atan2(hit.y_m, hit.x_m)));
            }
            WARN("impact-map.score, " << who << " (" << db.performers[p].height_m << " m), "
                                      << tp_grip_name((tp_grip)g) << ": largest r/a error "
                                      << worst);
            CHECK(r.watchdogs == 0);
            tp_simulation_free(sim);
        }
}

/* The tip's planned speed where the plan crosses the head, m/s, per note. */
static std::vector<double> planned_speeds(const tp_score &score)
{
    tp_planner *planner = tp_planner_new(&shipped_database(), score.notes[0].performer,
                                         score.notes[0].grip, 0.33);
    tp_error err;
    REQUIRE(tp_planner_add_score(planner, &score, nullptr, &err) == 0);
    const tp_skeleton *sk = tp_planner_skeleton(planner);
    std::vector<double> speeds(score.note_count, 0.0);
    for (int n = 0; n < score.note_count; n++) {
        const double step_s = 0.0002, onset = score.notes[n].onset_s;
        double previous_z = 1.0;
        for (double t = onset - 0.08; t < onset + 0.02; t += step_s) {
            tp_arm_target target;
            tp_planner_sample(planner, score.notes[n].hand, t, &target);
            tp_arm_pose pose;
            tp_arm_fk(sk, score.notes[n].hand, target.angle_rad, &pose);
            double z = pose.tip_m[2] - TP_MALLET_RADIUS_M;
            if (previous_z > 0 && z <= 0) {
                speeds[n] = (previous_z - z) / step_s;
                break;
            }
            previous_z = z;
        }
    }
    tp_planner_free(planner);
    return speeds;
}

/* dynamics.score's figures: legato speed and force by dynamic, accent
 * speed and force at mf, and the largest gap between the body's and the
 * plan's striking speeds (a share of the plan's). */
struct dynamics_figures {
    double speed[TP_DYNAMIC_COUNT], force[TP_DYNAMIC_COUNT];
    double accent_speed, accent_force, plan_gap;
};

static dynamics_figures play_dynamics(const score_file &file)
{
    tp_simulation *sim = new_simulation();
    run_result r = play(sim, file.score);
    tp_simulation_free(sim);
    CHECK(r.watchdogs == 0);
    std::vector<double> planned = planned_speeds(file.score);
    std::vector<double> speed[TP_DYNAMIC_COUNT], force[TP_DYNAMIC_COUNT];
    std::vector<double> accent_speed, accent_force;
    dynamics_figures out{};
    for (int n = 0; n < file.score.note_count; n++) {
        REQUIRE(r.primaries[n].time_s >= 0);
        const tp_score_note &note = file.score.notes[n];
        bool accent = note.variation == TP_ACCENT;
        (accent ? accent_speed : speed[note.dynamic]).push_back(r.primaries[n].velocity_mps);
        (accent ? accent_force : force[note.dynamic]).push_back(r.primaries[n].force_n);
        out.plan_gap =
            std::max(out.plan_gap, std::fabs(r.primaries[n].velocity_mps / planned[n] - 1));
    }
    for (int d = 0; d < TP_DYNAMIC_COUNT; d++) {
        out.speed[d] = mean(speed[d]);
        out.force[d] = mean(force[d]);
    }
    out.accent_speed = mean(accent_speed);
    out.accent_force = mean(accent_force);
    return out;
}

/* The targets of the dynamics at pp, mf and ff, legato and accent at mf. */
static void check_dynamics(const dynamics_figures &f)
{
    double v_pp = f.speed[TP_PP], v_mf = f.speed[TP_MF], v_ff = f.speed[TP_FF];
    double f_pp = f.force[TP_PP], f_mf = f.force[TP_MF], f_ff = f.force[TP_FF];
    /* the body strikes at the speed the plan strikes at */
    CHECK(f.plan_gap <= 0.06);
    CHECK(v_mf >= 1.3 * v_pp);
    CHECK(f_mf >= 1.3 * f_pp);
    CHECK(v_ff >= 1.3 * v_mf);
    CHECK(f_ff >= 1.3 * f_mf);
    /* the force follows the striking speed: the physics loses no dynamic range */
    CHECK(f_ff / f_mf >= 0.85 * (v_ff / v_mf));
    CHECK(f.accent_speed >= 1.4 * v_mf);
    CHECK(f.accent_force >= 1.4 * f_mf);
    /* Dahl 2000, 2004 (estimates): pp 1-2, mf 3-5, ff 7-10 m/s */
    CHECK(v_pp >= 1.0);
    CHECK(v_pp <= 2.0);
    CHECK(v_mf >= 3.0);
    CHECK(v_mf <= 5.0);
    CHECK(v_ff >= 7.0);
    CHECK(v_ff <= 10.0);
}

TEST_CASE("striking speed and peak force rise with the dynamic and with accents")
{
    for_each_player([](const char *who, tp_grip grip) {
        score_file file("data/scores/dynamics.score", who, grip);
        INFO(who << " " << tp_grip_name(grip));
        dynamics_figures f = play_dynamics(file);
        WARN("dynamics.score, " << who << " " << tp_grip_name(grip) << ": legato speed pp "
                                << f.speed[TP_PP] << ", mf " << f.speed[TP_MF] << ", ff "
                                << f.speed[TP_FF] << " m/s; force pp " << f.force[TP_PP]
                                << ", mf " << f.force[TP_MF] << ", ff " << f.force[TP_FF]
                                << " N; accent/legato mf v " << f.accent_speed / f.speed[TP_MF]
                                << " F " << f.accent_force / f.force[TP_MF]
                                << "; body/plan within " << 100 * f.plan_gap << " %");
        check_dynamics(f);
    });
}

namespace
{

/* Four strokes of one hand at one tempo: the mean speed and force of the
 * last three (the first one starts from the ready pose), the worst onset
 * error, the watchdog resets. */
struct stroke_figures {
    double speed_mps = 0, force_n = 0, worst_onset_s = 0;
    int watchdogs = 0;
};

stroke_figures four_strokes(const char *who, tp_grip grip, tp_variation variation,
                            tp_dynamic dynamic, double tempo_bpm)
{
    std::ostringstream text;
    text << "performer " << who << "\ngrip " << tp_grip_name(grip) << "\ntempo " << tempo_bpm
         << "\n";
    for (int i = 0; i < 4; i++)
        text << "R " << tp_variation_name(variation) << " one_third "
             << tp_dynamic_name(dynamic) << "\n";
    score_text parsed(text.str());
    const tp_score &score = parsed.score;
    tp_simulation *sim = new_simulation();
    run_result r = play(sim, score);
    tp_simulation_free(sim);
    stroke_figures out;
    out.watchdogs = r.watchdogs;
    for (int n = 0; n < score.note_count; n++) {
        REQUIRE(r.primaries[n].time_s >= 0);
        out.worst_onset_s = std::max(out.worst_onset_s,
                                     std::fabs(r.primaries[n].time_s - score.notes[n].onset_s));
        if (n > 0) {
            out.speed_mps += r.primaries[n].velocity_mps / (score.note_count - 1);
            out.force_n += r.primaries[n].force_n / (score.note_count - 1);
        }
    }
    return out;
}

const double sweep_tempi_bpm[] = {40.0, 90.0, 150.0, 240.0};
const int sweep_tempo_count = 4;

/* Every variation and dynamic of the default performer, each grip, at each
 * tempo of sweep_tempi_bpm (found once). */
struct dynamics_sweep {
    stroke_figures at[TP_GRIP_COUNT][TP_VARIATION_COUNT][TP_DYNAMIC_COUNT][sweep_tempo_count];
    dynamics_sweep()
    {
        const char *who = shipped_database().performers[0].name;
        for (int g = 0; g < TP_GRIP_COUNT; g++)
            for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
                for (int d = 0; d < TP_DYNAMIC_COUNT; d++)
                    for (int t = 0; t < sweep_tempo_count; t++)
                        at[g][v][d][t] = four_strokes(who, (tp_grip)g, (tp_variation)v,
                                                      (tp_dynamic)d, sweep_tempi_bpm[t]);
    }
};

const dynamics_sweep &shipped_sweep()
{
    static dynamics_sweep sweep;
    return sweep;
}

} // namespace

TEST_CASE("every variation and dynamic strikes alike from 40 to 240 bpm: speed and force "
          "within 10 %")
{
    const dynamics_sweep &sweep = shipped_sweep();
    double worst_speed = 0, worst_force = 0;
    std::string worst;
    for (int g = 0; g < TP_GRIP_COUNT; g++)
        for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
            for (int d = 0; d < TP_DYNAMIC_COUNT; d++) {
                std::vector<double> speeds, forces;
                std::ostringstream row;
                row << tp_grip_name((tp_grip)g) << " " << tp_variation_name((tp_variation)v)
                    << " " << tp_dynamic_name((tp_dynamic)d) << ":";
                for (int t = 0; t < sweep_tempo_count; t++) {
                    const stroke_figures &f = sweep.at[g][v][d][t];
                    speeds.push_back(f.speed_mps);
                    forces.push_back(f.force_n);
                    row << " " << sweep_tempi_bpm[t] << " bpm " << f.speed_mps << " m/s "
                        << f.force_n << " N;";
                    CHECK(f.watchdogs == 0);
                }
                INFO(row.str());
                double speed_mean = mean(speeds), force_mean = mean(forces);
                for (int t = 0; t < sweep_tempo_count; t++) {
                    double speed_off = std::fabs(speeds[t] / speed_mean - 1);
                    double force_off = std::fabs(forces[t] / force_mean - 1);
                    CHECK(speed_off <= 0.10);
                    CHECK(force_off <= 0.10);
                    if (speed_off > worst_speed)
                        worst = row.str();
                    worst_speed = std::max(worst_speed, speed_off);
                    worst_force = std::max(worst_force, force_off);
                }
                if (d == TP_PP || d == TP_MF || d == TP_FF)
                    WARN(row.str());
            }
    WARN("40..240 bpm: speeds within " << 100 * worst_speed << " % and forces within "
                                       << 100 * worst_force
                                       << " % of their means; widest: " << worst);
}

TEST_CASE(
    "the dynamics span a timpanist's (pp 1-2; mf 3-5; ff 7-10 m/s) and rise through every "
    "step; accents strike about twice as fast as legato")
{
    const dynamics_sweep &sweep = shipped_sweep();
    const int at_90 = 1;
    for (int g = 0; g < TP_GRIP_COUNT; g++) {
        INFO(tp_grip_name((tp_grip)g));
        const stroke_figures(*legato)[sweep_tempo_count] = sweep.at[g][TP_LEGATO];
        const stroke_figures(*accent)[sweep_tempo_count] = sweep.at[g][TP_ACCENT];
        CHECK(legato[TP_PP][at_90].speed_mps >= 1.0);
        CHECK(legato[TP_PP][at_90].speed_mps <= 2.0);
        CHECK(legato[TP_MF][at_90].speed_mps >= 3.0);
        CHECK(legato[TP_MF][at_90].speed_mps <= 5.0);
        CHECK(legato[TP_FF][at_90].speed_mps >= 7.0);
        CHECK(legato[TP_FF][at_90].speed_mps <= 10.0);
        for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
            for (int d = 1; d < TP_DYNAMIC_COUNT; d++)
                for (int t = 0; t < sweep_tempo_count; t++) {
                    const stroke_figures &softer = sweep.at[g][v][d - 1][t],
                                         &louder = sweep.at[g][v][d][t];
                    INFO(tp_variation_name((tp_variation)v)
                         << " " << tp_dynamic_name((tp_dynamic)(d - 1)) << " -> "
                         << tp_dynamic_name((tp_dynamic)d) << " at " << sweep_tempi_bpm[t]
                         << " bpm");
                    CHECK(louder.speed_mps > softer.speed_mps);
                    CHECK(louder.force_n > softer.force_n);
                }
        std::ostringstream ratios;
        for (int d = 0; d < TP_DYNAMIC_COUNT; d++) {
            double ratio = accent[d][at_90].speed_mps / legato[d][at_90].speed_mps;
            ratios << " " << tp_dynamic_name((tp_dynamic)d) << " " << ratio;
            /* Dahl 2000, 2004: accents about twice the striking speed; at f
             * and ff the stroke model's ceiling holds them lower */
            CHECK(ratio >= (d <= TP_MF ? 1.6 : 1.3));
            CHECK(ratio <= 2.4);
        }
        WARN(tp_grip_name((tp_grip)g)
             << " at 90 bpm: legato pp " << legato[TP_PP][at_90].speed_mps << ", mf "
             << legato[TP_MF][at_90].speed_mps << ", ff " << legato[TP_FF][at_90].speed_mps
             << " m/s; accent/legato speed by dynamic:" << ratios.str());
    }
}

namespace
{

/* Strokes of both hands, alternating, and what the body did: watchdog
 * resets, onset and r/a errors, each joint's range (in the right arm's
 * convention) and its largest change between frames of a 500 Hz motion. */
struct sweep_result {
    int watchdogs = 0, missing = 0;
    double worst_onset_s = 0, worst_r = 0, largest_step_rad = 0;
    double low_rad[TP_ARM_DOF], high_rad[TP_ARM_DOF];
};

sweep_result play_and_watch(const std::string &text)
{
    score_text parsed(text);
    const tp_score &score = parsed.score;
    tp_error err;
    tp_simulation *sim = new_simulation();
    REQUIRE(tp_simulation_play_score(sim, &score, 0.0, &err) == 0);
    sweep_result out;
    for (int j = 0; j < TP_ARM_DOF; j++) {
        out.low_rad[j] = INFINITY;
        out.high_rad[j] = -INFINITY;
    }
    run_result r;
    r.primaries.assign(score.note_count, tp_impact{});
    for (tp_impact &p : r.primaries)
        p.time_s = -1;
    double previous[TP_HAND_COUNT][TP_ARM_DOF];
    tp_simulation_angles(sim, previous);
    const double end_s = tp_simulation_score_end_s(sim) + 0.2;
    for (long step = 1; tp_simulation_time_s(sim) < end_s; step++) {
        tp_simulation_step(sim);
        take_events(sim, r);
        if (step % 2)
            continue;
        double angles[TP_HAND_COUNT][TP_ARM_DOF], right[TP_ARM_DOF];
        tp_simulation_angles(sim, angles);
        for (int h = 0; h < TP_HAND_COUNT; h++) {
            tp_arm_mirror(angles[h], right);
            const double *q = h == TP_RIGHT ? angles[h] : right;
            for (int j = 0; j < TP_ARM_DOF; j++) {
                out.low_rad[j] = std::min(out.low_rad[j], q[j]);
                out.high_rad[j] = std::max(out.high_rad[j], q[j]);
                out.largest_step_rad =
                    std::max(out.largest_step_rad, std::fabs(angles[h][j] - previous[h][j]));
                previous[h][j] = angles[h][j];
            }
        }
    }
    out.watchdogs = r.watchdogs;
    for (int n = 0; n < score.note_count; n++) {
        const tp_impact &p = r.primaries[n];
        if (p.time_s < 0) {
            out.missing++;
            continue;
        }
        out.worst_onset_s =
            std::max(out.worst_onset_s, std::fabs(p.time_s - score.notes[n].onset_s));
        out.worst_r =
            std::max(out.worst_r, std::fabs(p.r - tp_location_radius(score.notes[n].location)));
    }
    tp_simulation_free(sim);
    return out;
}

} // namespace

TEST_CASE("every performer with either grip plays every variation and location at pp and ff "
          "and 40 and 200 bpm on time and on the spot inside the joint ranges with no reset")
{
    const double tolerance_rad = 3.0 * M_PI / 180;
    double worst_onset_s = 0, worst_r = 0, worst_step_rad = 0;
    for_each_player([&](const char *who, tp_grip grip) {
        tp_skeleton sk;
        const tp_gesture_db &db = shipped_database();
        int p = tp_gesture_db_performer(&db, who);
        tp_skeleton_build(&sk, db.performers[p].height_m, db.performers[p].mass_kg, grip);
        double low[TP_ARM_DOF], high[TP_ARM_DOF];
        for (int j = 0; j < TP_ARM_DOF; j++) {
            low[j] = INFINITY;
            high[j] = -INFINITY;
        }
        for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
            for (int l = 0; l < TP_LOCATION_COUNT; l++)
                for (const char *dynamic : {"pp", "ff"})
                    for (int tempo_bpm : {40, 200}) {
                        std::string stroke = std::string(tp_variation_name((tp_variation)v)) +
                                             " " + tp_location_name((tp_location)l) + " " +
                                             dynamic + "\n";
                        std::string text = std::string("performer ") + who + "\ngrip " +
                                           tp_grip_name(grip) + "\ntempo " +
                                           std::to_string(tempo_bpm) + "\n";
                        for (int i = 0; i < 4; i++)
                            text += (i % 2 ? "L " : "R ") + stroke;
                        sweep_result r = play_and_watch(text);
                        INFO(text);
                        CHECK(r.watchdogs == 0);
                        CHECK(r.missing == 0);
                        CHECK(r.worst_onset_s <= 0.005);
                        CHECK(r.worst_r <= 0.05);
                        CHECK(r.largest_step_rad <= 20 * M_PI / 180);
                        worst_onset_s = std::max(worst_onset_s, r.worst_onset_s);
                        worst_r = std::max(worst_r, r.worst_r);
                        worst_step_rad = std::max(worst_step_rad, r.largest_step_rad);
                        for (int j = 0; j < TP_ARM_DOF; j++) {
                            low[j] = std::min(low[j], r.low_rad[j]);
                            high[j] = std::max(high[j], r.high_rad[j]);
                        }
                    }
        std::ostringstream ranges;
        for (int j = 0; j < TP_ARM_DOF; j++) {
            INFO(who << " " << tp_grip_name(grip) << " " << tp_arm_dof_name((tp_arm_dof)j));
            CHECK(low[j] >= sk.dof_min[j] - tolerance_rad);
            CHECK(high[j] <= sk.dof_max[j] + tolerance_rad);
            ranges << " " << tp_arm_dof_name((tp_arm_dof)j) << " "
                   << std::lround(low[j] * 180 / M_PI) << ".."
                   << std::lround(high[j] * 180 / M_PI) << " ["
                   << std::lround(sk.dof_min[j] * 180 / M_PI) << ", "
                   << std::lround(sk.dof_max[j] * 180 / M_PI) << "]";
        }
        WARN("simulated joint ranges, " << who << " " << tp_grip_name(grip)
                                        << " (deg):" << ranges.str());
    });
    WARN("every performer, grip, variation and location at pp and ff, 40 and 200 bpm: onsets "
         "within "
         << 1000 * worst_onset_s << " ms, r/a within " << worst_r
         << ", largest joint change between 500 Hz frames " << worst_step_rad * 180 / M_PI
         << " deg");
}

TEST_CASE("repeated identical legato strokes strike alike")
{
    for_each_player([](const char *who, tp_grip grip) {
        score_file file("data/scores/consistency.score", who, grip);
        tp_simulation *sim = new_simulation();
        run_result r = play(sim, file.score);
        tp_simulation_free(sim);
        INFO(who << " " << tp_grip_name(grip));
        std::vector<double> speeds, forces;
        for (size_t n = 1; n < r.primaries.size(); n++) {
            REQUIRE(r.primaries[n].time_s >= 0);
            speeds.push_back(r.primaries[n].velocity_mps);
            forces.push_back(r.primaries[n].force_n);
        }
        double cv_speed = coefficient_of_variation(speeds),
               cv_force = coefficient_of_variation(forces);
        double peak_ratio = *std::max_element(forces.begin(), forces.end()) / median(forces);
        WARN("consistency.score, " << who << " " << tp_grip_name(grip) << ": speed CV "
                                   << 100 * cv_speed << " %, force CV " << 100 * cv_force
                                   << " %, loudest/median force " << peak_ratio);
        CHECK(cv_speed <= 0.03);
        CHECK(cv_force <= 0.03);
        CHECK(peak_ratio <= 1.15);
        CHECK(*std::max_element(speeds.begin(), speeds.end()) / median(speeds) <= 1.15);
        CHECK(r.watchdogs == 0);
    });
}

TEST_CASE("the French grip's tip travels at least 1.8 times the German one's")
{
    run_result german = play_file("tests/scores/grip-german.score");
    run_result french = play_file("tests/scores/grip-french.score");
    double g = german.range_m[TP_RIGHT], f = french.range_m[TP_RIGHT];
    WARN("tip vertical range: German " << 1000 * g << " mm (Bouenard 179), French " << 1000 * f
                                       << " mm (434), ratio " << f / g);
    CHECK(f >= 1.8 * g);
    CHECK(g >= 0.6 * 0.179);
    CHECK(g <= 1.5 * 0.179);
    CHECK(f >= 0.6 * 0.434);
    CHECK(f <= 1.5 * 0.434);
}

TEST_CASE("contacts last 3 to 8 ms and rebounds are contacts of their own")
{
    run_result r = play_file("data/scores/demo.score");
    double shortest = 1e9, longest = 0;
    int rebounds = 0;
    int strays = 0;
    for (const tp_impact &c : r.contacts) {
        if (c.note < 0) {
            strays++;
            continue;
        }
        if (c.primary) {
            shortest = std::min(shortest, c.contact_ms);
            longest = std::max(longest, c.contact_ms);
            CHECK(c.contact_ms >= 3.0);
            CHECK(c.contact_ms <= 8.0);
        } else {
            rebounds++;
            REQUIRE(c.note >= 0);
            REQUIRE(r.primaries[c.note].time_s >= 0);
            CHECK(c.time_s > r.primaries[c.note].time_s);
            CHECK(c.hand == r.primaries[c.note].hand);
        }
        CHECK(c.force_n > 0);
        CHECK(c.impulse_ns > 0);
        CHECK(c.velocity_mps >= 0);
    }
    for (size_t n = 0; n < r.primaries.size(); n++)
        CHECK(r.primaries[n].time_s >= 0);
    WARN("demo.score: " << r.contacts.size() << " contacts (" << rebounds << " rebounds, "
                        << strays << " away from any note), primary contacts " << shortest
                        << " to " << longest << " ms");
    CHECK(strays == 0);
}

TEST_CASE("every impact event precedes the end of its contact with the same onset")
{
    run_result r = play_file("data/scores/fig8-mixed.score");
    std::vector<tp_impact> open[TP_HAND_COUNT];
    for (const tp_event &e : r.events) {
        if (e.kind == TP_EVENT_IMPACT) {
            CHECK(open[e.impact.hand].empty());
            open[e.impact.hand].push_back(e.impact);
        } else if (e.kind == TP_EVENT_CONTACT_END) {
            REQUIRE(open[e.impact.hand].size() == 1);
            CHECK(open[e.impact.hand][0].time_s == e.impact.time_s);
            CHECK(open[e.impact.hand][0].force_n <= e.impact.force_n);
            open[e.impact.hand].clear();
        }
    }
}

TEST_CASE("automatic gains play Figure 6's legato evenly; deliberately bad gains do not")
{
    score_file file("data/scores/fig6-legato.score");
    tp_simulation *sim = new_simulation();
    run_result good = play(sim, file.score);
    tp_simulation_free(sim);
    sim = new_simulation();
    tp_error err;
    /* a hand-tuned elbow, half the automatic stiffness and undamped, driven
     * by the paper's explicit law: the paper's hand tuning gone wrong */
    REQUIRE(tp_simulation_set_gains(sim, "elbow_flex", 45.0, 0.0, &err) == 0);
    run_result bad = play(sim, file.score);
    tp_simulation_free(sim);
    auto spread = [](const run_result &r) {
        std::vector<double> forces;
        for (const tp_impact &p : r.primaries)
            forces.push_back(p.time_s >= 0 ? p.force_n : 0.0);
        return *std::max_element(forces.begin(), forces.end()) / median(forces);
    };
    WARN("fig6-legato.score: loudest/median force, automatic gains "
         << spread(good) << ", bad gains " << spread(bad));
    CHECK(spread(good) <= 1.15);
    CHECK(spread(bad) >= 1.5);
}

TEST_CASE("absurd gains trip the watchdog, which resets the body and keeps running")
{
    score_file file("data/scores/fig6-legato.score");
    tp_simulation *sim = new_simulation();
    tp_error err;
    for (int d = 0; d < TP_ARM_DOF; d++)
        REQUIRE(tp_simulation_set_gains(sim, tp_arm_dof_name((tp_arm_dof)d), 1e9, 0.0, &err) ==
                0);
    run_result wild = play(sim, file.score);
    WARN("absurd gains: " << wild.watchdogs << " watchdog resets");
    CHECK(wild.watchdogs >= 1);
    bool explained = false;
    for (const tp_event &e : wild.events)
        if (e.kind == TP_EVENT_WATCHDOG)
            explained = std::string(e.message).find("reset") != std::string::npos;
    CHECK(explained);
    double left[3], right[3];
    tp_simulation_tips(sim, left, right);
    CHECK(std::isfinite(left[2] + right[2]));
    tp_simulation_auto_gains(sim);
    run_result calm = play(sim, file.score);
    CHECK(calm.watchdogs == 0);
    for (const tp_impact &p : calm.primaries)
        CHECK(p.time_s >= 0);
    tp_simulation_free(sim);
}

TEST_CASE("two runs of the same score give identical events")
{
    run_result a = play_file("data/scores/fig7-accel-decel.score");
    run_result b = play_file("data/scores/fig7-accel-decel.score");
    REQUIRE(a.events.size() == b.events.size());
    REQUIRE(!a.events.empty());
    for (size_t i = 0; i < a.events.size(); i++) {
        CHECK(a.events[i].kind == b.events[i].kind);
        check_same_contact(a.events[i].impact, b.events[i].impact);
    }
}

TEST_CASE("a live hit lands when it was planned to, now or at a future time")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    REQUIRE(tp_simulation_prepare_live(sim, &err) == 0);
    for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++) {
        double latency = tp_simulation_hit_latency_s(sim, (tp_variation)v, TP_MF, 90.0);
        WARN("live latency " << tp_variation_name((tp_variation)v)
                             << " mf at 90 bpm: " << 1000 * latency << " ms");
        CHECK(latency > 0.0);
        CHECK(latency < 2.0);
    }
    tp_hit hit = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, -1.0, 1};
    double soon_s = 0, later_s = 0;
    REQUIRE(tp_simulation_hit(sim, &hit, &soon_s, &err) == 0);
    CHECK(soon_s == Approx(tp_simulation_time_s(sim) +
                           tp_simulation_hit_latency_s(sim, TP_LEGATO, TP_MF, 90.0)));
    hit.hand = TP_LEFT;
    hit.dynamic = TP_FF;
    hit.impact_s = soon_s + 1.5;
    REQUIRE(tp_simulation_hit(sim, &hit, &later_s, &err) == 0);
    CHECK(later_s == hit.impact_s);
    run_result r;
    std::vector<tp_impact> primaries = step_until(sim, later_s + 0.5, r);
    REQUIRE(primaries.size() == 2);
    WARN("live hits: errors " << 1000 * (primaries[0].time_s - soon_s) << " ms and "
                              << 1000 * (primaries[1].time_s - later_s) << " ms");
    CHECK(primaries[0].hand == TP_RIGHT);
    CHECK(primaries[1].hand == TP_LEFT);
    CHECK(primaries[0].note == -1);
    CHECK(std::fabs(primaries[0].time_s - soon_s) < 0.003);
    CHECK(std::fabs(primaries[1].time_s - later_s) < 0.003);
    tp_simulation_free(sim);
}

TEST_CASE("a live hit lands on its planned time at its dynamic's speed at any tempo from 30 to "
          "300 bpm")
{
    // within 1 ms up to 240 bpm, 2 ms at the 300 bpm end of /tempo's range
    tp_simulation *sim = new_simulation();
    tp_error err;
    REQUIRE(tp_simulation_prepare_live(sim, &err) == 0);
    const double tempi_bpm[] = {30.0, 60.0, 150.0, 240.0, 300.0};
    const tp_dynamic dynamics[] = {TP_PP, TP_MF, TP_FF};
    double worst_ms = 0.0, worst_speed = 0.0, worst_force = 0.0;
    int hits = 0;
    for (int v = 0; v < TP_SINGLE_VARIATION_COUNT; v++)
        for (tp_dynamic dynamic : dynamics) {
            std::vector<double> speeds, forces;
            for (double tempo_bpm : tempi_bpm) {
                tp_hit hit = {TP_RIGHT, (tp_variation)v, TP_ONE_THIRD, dynamic, tempo_bpm, -1.0,
                              1};
                double planned_s = 0;
                REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
                run_result r;
                while (tp_simulation_time_s(sim) < planned_s + 0.6) {
                    tp_simulation_step(sim);
                    take_events(sim, r);
                }
                for (const tp_impact &c : r.contacts)
                    if (c.primary) {
                        double error_ms = 1000 * std::fabs(c.time_s - planned_s);
                        CHECK(error_ms < (tempo_bpm <= 240.0 ? 1.0 : 2.0));
                        worst_ms = std::fmax(worst_ms, error_ms);
                        speeds.push_back(c.velocity_mps);
                        forces.push_back(c.force_n);
                        hits++;
                    }
            }
            /* the dynamic's speed and force whatever the /tempo */
            INFO(tp_variation_name((tp_variation)v) << " " << tp_dynamic_name(dynamic));
            double speed_mean = mean(speeds), force_mean = mean(forces);
            for (size_t i = 0; i < speeds.size(); i++) {
                worst_speed = std::fmax(worst_speed, std::fabs(speeds[i] / speed_mean - 1));
                worst_force = std::fmax(worst_force, std::fabs(forces[i] / force_mean - 1));
                CHECK(std::fabs(speeds[i] / speed_mean - 1) <= 0.10);
                CHECK(std::fabs(forces[i] / force_mean - 1) <= 0.10);
            }
            if (v == TP_LEGATO && dynamic == TP_MF)
                WARN("live legato mf after /tempo 30 and /tempo 300: "
                     << speeds.front() << " and " << speeds.back() << " m/s, " << forces.front()
                     << " and " << forces.back() << " N");
        }
    WARN("live hits at 30..300 bpm, pp, mf and ff: "
         << hits << " primaries, worst error " << worst_ms << " ms; speeds within "
         << 100 * worst_speed << " %, forces within " << 100 * worst_force
         << " % of their means");
    CHECK(hits == TP_SINGLE_VARIATION_COUNT * 5 * 3);
    tp_simulation_free(sim);
}

TEST_CASE("a live hit's id comes back in its impact, and one not played is reported")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    tp_hit hit = {TP_LEFT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, -1.0, 41};
    double planned_s = 0;
    REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    CHECK(tp_simulation_live_pending(sim) == 1);
    run_result r;
    while (tp_simulation_time_s(sim) < planned_s + 0.5) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    int primaries = 0;
    for (const tp_impact &c : r.contacts)
        if (c.primary) {
            primaries++;
            CHECK(c.hit == 41);
            CHECK(c.note == -1);
        }
    CHECK(primaries == 1);
    CHECK(tp_simulation_live_pending(sim) == 0);
    tp_simulation_free(sim);
    /* the left hand not simulated: its stroke never reaches the head */
    sim = new_simulation(0, 1u << TP_RIGHT);
    hit.id = 42;
    REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    run_result limp;
    while (tp_simulation_time_s(sim) < planned_s + 0.5) {
        tp_simulation_step(sim);
        take_events(sim, limp);
    }
    int unplayed = 0;
    for (const tp_event &e : limp.events)
        if (e.kind == TP_EVENT_HIT_UNPLAYED) {
            unplayed++;
            CHECK(e.impact.hit == 42);
            CHECK(std::string(e.message).find("did not reach the head") != std::string::npos);
        }
    CHECK(unplayed == 1);
    CHECK(tp_simulation_live_pending(sim) == 0);
    tp_simulation_free(sim);
}

TEST_CASE("live hits are bounded, wait off the planner until due, and can be cleared")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    double planned_s = 0;
    for (int i = 0; i < TP_LIVE_STROKES_MAX; i++) {
        /* descending timetags, an hour ahead */
        tp_hit hit = {i % 2 ? TP_LEFT : TP_RIGHT,
                      TP_LEGATO,
                      TP_ONE_THIRD,
                      TP_MF,
                      90.0,
                      3600.0 + 0.5 * (TP_LIVE_STROKES_MAX - i),
                      i};
        REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    }
    tp_hit more = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, -1.0, 999};
    CHECK(tp_simulation_hit(sim, &more, &planned_s, &err) == -1);
    CHECK(std::string(err.msg).find("256 live strokes") != std::string::npos);
    CHECK(tp_simulation_live_pending(sim) == TP_LIVE_STROKES_MAX);
    for (int i = 0; i < 100; i++)
        tp_simulation_step(sim);
    /* one stroke per hand may be planned (the hand had none ahead), not all */
    CHECK(tp_simulation_score_end_s(sim) < 0);
    CHECK(tp_simulation_clear_hits(sim) == TP_LIVE_STROKES_MAX);
    CHECK(tp_simulation_live_pending(sim) == 0);
    REQUIRE(tp_simulation_hit(sim, &more, &planned_s, &err) == 0);
    run_result r;
    while (tp_simulation_time_s(sim) < planned_s + 0.5) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    int primaries = 0;
    for (const tp_impact &c : r.contacts)
        primaries += c.primary && c.hit == 999;
    CHECK(primaries == 1);
    tp_simulation_free(sim);
}

TEST_CASE("a live hit too close to its hand's strokes is refused, saying when the hand is free")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    double planned_s = 0;
    tp_hit first = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, 5.0, 1};
    REQUIRE(tp_simulation_hit(sim, &first, &planned_s, &err) == 0);
    tp_hit soon = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, 5.1, 2};
    CHECK(tp_simulation_hit(sim, &soon, &planned_s, &err) == -1);
    CHECK(std::string(err.msg).find("too soon after the right hand's stroke at 5.000 s") == 0);
    CHECK(std::string(err.msg).find("the hand is free from") != std::string::npos);
    tp_hit before = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, 4.9, 3};
    CHECK(tp_simulation_hit(sim, &before, &planned_s, &err) == -1);
    CHECK(std::string(err.msg).find("too close before the right hand's stroke at 5.000 s") ==
          0);
    /* the other hand is free; so is this one early enough, and late enough */
    tp_hit left = {TP_LEFT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, 5.05, 4};
    CHECK(tp_simulation_hit(sim, &left, &planned_s, &err) == 0);
    double free_s = tp_simulation_hand_free_s(sim, TP_RIGHT, TP_LEGATO, TP_MF, 90.0);
    CHECK(free_s > 5.1);
    tp_hit later = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, free_s + 0.001, 5};
    CHECK(tp_simulation_hit(sim, &later, &planned_s, &err) == 0);
    tp_hit earlier = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, 3.0, 6};
    CHECK(tp_simulation_hit(sim, &earlier, &planned_s, &err) == 0);
    CHECK(tp_simulation_live_pending(sim) == 4);
    WARN("a live legato mf at 90 bpm needs " << free_s - 5.0 << " s after the hand's stroke");
    tp_simulation_free(sim);
}

TEST_CASE("a live hit too close to a playing score's stroke on its hand is refused")
{
    tp_performer_names performers = shipped_performers();
    tp_score score{};
    tp_error err;
    REQUIRE(tp_score_parse("start 2.0\ntempo 60\nR legato one_third\nR legato one_third\n",
                           "two.score", &performers, &score, &err) == 0);
    tp_simulation *sim = new_simulation();
    REQUIRE(tp_simulation_play_score(sim, &score, 0.0, &err) == 0);
    double planned_s = 0;
    tp_hit clash = {TP_RIGHT, TP_ACCENT, TP_ONE_THIRD, TP_FF, 90.0, 2.15, 1};
    CHECK(tp_simulation_hit(sim, &clash, &planned_s, &err) == -1);
    CHECK(std::string(err.msg).find("right hand's stroke at 2.000 s") != std::string::npos);
    tp_hit other_hand = {TP_LEFT, TP_ACCENT, TP_ONE_THIRD, TP_FF, 90.0, 2.15, 2};
    CHECK(tp_simulation_hit(sim, &other_hand, &planned_s, &err) == 0);
    tp_simulation_free(sim);
    tp_score_free(&score);
}

TEST_CASE("gains are refused for unknown joints and negative values, the kinematic mode too")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    CHECK(tp_simulation_set_gains(sim, "knee", 1.0, 1.0, &err) == -1);
    CHECK(std::string(err.msg).find("knee") != std::string::npos);
    CHECK(tp_simulation_set_gains(sim, "wrist_flex", -1.0, 1.0, &err) == -1);
    CHECK(tp_simulation_set_gains(sim, "wrist_flex", 1.0, NAN, &err) == -1);
    CHECK(tp_simulation_set_gains(sim, "grip_y", 2.0, 0.1, &err) == 0);
    tp_simulation_free(sim);
    tp_simulation_config config;
    tp_simulation_config_default(&config, &shipped_database());
    config.kinematic = 1;
    CHECK(tp_simulation_new(&config, &err) == nullptr);
    CHECK(std::string(err.msg).find("kinematic") != std::string::npos);
    config.kinematic = 0;
    config.rate_hz = 100.0;
    CHECK(tp_simulation_new(&config, &err) == nullptr);
}

TEST_CASE("an idle body holds the planner's ready pose: its tips on the plan's kinematics")
{
    tp_simulation *sim = new_simulation();
    tp_planner *planner = tp_planner_new(&shipped_database(), 0, TP_GERMAN, 0.33);
    REQUIRE(planner);
    for (int i = 0; i < 1000; i++)
        tp_simulation_step(sim);
    double tips[TP_HAND_COUNT][3];
    tp_simulation_tips(sim, tips[TP_LEFT], tips[TP_RIGHT]);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        tp_arm_target ready;
        tp_planner_sample(planner, (tp_hand)h, tp_simulation_time_s(sim), &ready);
        tp_arm_pose pose;
        tp_arm_fk(tp_simulation_skeleton(sim), (tp_hand)h, ready.angle_rad, &pose);
        double error = std::sqrt(std::pow(tips[h][0] - pose.tip_m[0], 2) +
                                 std::pow(tips[h][1] - pose.tip_m[1], 2) +
                                 std::pow(tips[h][2] - pose.tip_m[2], 2));
        WARN(tp_hand_name((tp_hand)h)
             << " tip after 1 s at ready: " << 1000 * error << " mm from the plan");
        CHECK(error < 0.003);
    }
    tp_planner_free(planner);
    tp_simulation_free(sim);
}

TEST_CASE("stopping a score plays no stroke whose impact had not come")
{
    score_file file("data/scores/timing.score");
    tp_simulation *sim = new_simulation();
    tp_error err;
    REQUIRE(tp_simulation_play_score(sim, &file.score, 0.0, &err) == 0);
    const double stop_s = file.score.notes[10].onset_s + 0.01;
    run_result r;
    while (tp_simulation_time_s(sim) < stop_s) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    tp_simulation_stop_score(sim);
    CHECK(tp_simulation_score_end_s(sim) < 0);
    while (tp_simulation_time_s(sim) < stop_s + 3.0) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    int primaries = 0;
    for (const tp_impact &c : r.contacts)
        if (c.primary && c.note >= 0) {
            primaries++;
            CHECK(c.note <= 10);
        }
    CHECK(primaries == 11);
    CHECK(r.watchdogs == 0);
    tp_simulation_free(sim);
}

TEST_CASE("stopping a score at any moment of a stroke's cycle leaves the body calm")
{
    /* Four legato strokes of the right hand at 90 bpm; the score is stopped
     * at 60 moments across the third stroke's cycle (from its preparation
     * through the impact to its rebound), each in a fresh simulation. */
    const char *text = "start 1.0\ntempo 90\nR legato one_third\nR legato one_third\n"
                       "R accent one_third ff\nR legato one_third\n";
    tp_performer_names performers = shipped_performers();
    tp_score score{};
    tp_error err;
    REQUIRE(tp_score_parse(text, "four.score", &performers, &score, &err) == 0);
    const double impact_s = score.notes[2].onset_s;
    int resets = 0, moments = 0, late_contacts = 0;
    for (double stop_s = impact_s - 0.60; stop_s < impact_s + 0.06; stop_s += 0.011) {
        tp_simulation *sim = new_simulation();
        REQUIRE(tp_simulation_play_score(sim, &score, 0.0, &err) == 0);
        run_result r;
        while (tp_simulation_time_s(sim) < stop_s) {
            tp_simulation_step(sim);
            take_events(sim, r);
        }
        tp_simulation_stop_score(sim);
        run_result after;
        while (tp_simulation_time_s(sim) < stop_s + 2.0) {
            tp_simulation_step(sim);
            take_events(sim, after);
        }
        resets += after.watchdogs;
        for (const tp_impact &c : after.contacts)
            late_contacts += c.primary && c.note > 2;
        moments++;
        tp_simulation_free(sim);
    }
    WARN("a score stopped at " << moments << " moments of a stroke's cycle: " << resets
                               << " watchdog resets, " << late_contacts
                               << " later notes struck");
    CHECK(moments >= 60);
    CHECK(resets == 0);
    CHECK(late_contacts == 0);
    tp_score_free(&score);
}

TEST_CASE("a live hit after a stopped score plays as itself, not as a dropped note")
{
    std::string text = "start 1.0\ntempo 60\n";
    for (int i = 0; i < 8; i++)
        text += "R legato one_third\n";
    tp_performer_names performers = shipped_performers();
    tp_score score{};
    tp_error err;
    REQUIRE(tp_score_parse(text.c_str(), "eight.score", &performers, &score, &err) == 0);
    tp_simulation *sim = new_simulation();
    REQUIRE(tp_simulation_play_score(sim, &score, 0.0, &err) == 0);
    const double stop_s = score.notes[1].onset_s + 0.01;
    run_result r;
    while (tp_simulation_time_s(sim) < stop_s) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    tp_simulation_stop_score(sim);
    /* the hit lands when the dropped note 3 would have */
    tp_hit hit = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, score.notes[3].onset_s, 1};
    double planned_s = 0;
    REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
    REQUIRE(planned_s == hit.impact_s);
    while (tp_simulation_time_s(sim) < planned_s + 1.0) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    std::vector<tp_impact> after;
    for (const tp_impact &c : r.contacts)
        if (c.primary && c.time_s > stop_s)
            after.push_back(c);
    REQUIRE(after.size() == 1);
    CHECK(after[0].note == -1);
    CHECK(std::fabs(after[0].time_s - planned_s) < 0.003);
    tp_simulation_free(sim);
    tp_score_free(&score);
}

/* A simulation of one hand with the score loaded (made on this thread:
 * making simulations is not thread-safe, stepping them is). */
static tp_simulation *one_hand(const tp_score &score, tp_hand hand)
{
    tp_simulation *sim = new_simulation(0, 1u << hand);
    tp_error err;
    REQUIRE(tp_simulation_play_score(sim, &score, 0.0, &err) == 0);
    return sim;
}

/* Steps a loaded simulation to its score's end, on the calling thread,
 * collecting its events (no Catch assertion here: it may run on a thread). */
static void step_to_end(tp_simulation *sim, run_result *out)
{
    tp_error err;
    if (tp_simulation_prepare_thread(&err) != 0)
        return;
    double end_s = tp_simulation_score_end_s(sim) + 0.2;
    double low[TP_HAND_COUNT] = {1e9, 1e9}, high[TP_HAND_COUNT] = {-1e9, -1e9};
    while (tp_simulation_time_s(sim) < end_s) {
        tp_simulation_step(sim);
        take_events(sim, *out);
        double tips[TP_HAND_COUNT][3];
        tp_simulation_tips(sim, tips[TP_LEFT], tips[TP_RIGHT]);
        for (int h = 0; h < TP_HAND_COUNT; h++) {
            low[h] = std::min(low[h], tips[h][2]);
            high[h] = std::max(high[h], tips[h][2]);
        }
    }
    for (int h = 0; h < TP_HAND_COUNT; h++)
        out->range_m[h] = high[h] - low[h];
}

static void play_one_hand(const tp_score &score, tp_hand hand, run_result *out)
{
    tp_simulation *sim = one_hand(score, hand);
    step_to_end(sim, out);
    tp_simulation_free(sim);
}

TEST_CASE("each hand simulated alone strikes as in the simulation of both hands")
{
    score_file file("data/scores/fig8-mixed.score");
    tp_simulation *both_sim = new_simulation();
    run_result both = play(both_sim, file.score);
    tp_simulation_free(both_sim);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        INFO(tp_hand_name((tp_hand)h));
        run_result alone;
        play_one_hand(file.score, (tp_hand)h, &alone);
        std::vector<tp_impact> expected;
        for (const tp_impact &c : both.contacts)
            if (c.hand == h)
                expected.push_back(c);
        REQUIRE(!expected.empty());
        REQUIRE(alone.contacts.size() == expected.size());
        double worst_time_s = 0, worst_force = 0;
        for (size_t i = 0; i < expected.size(); i++) {
            const tp_impact &a = alone.contacts[i], &b = expected[i];
            CHECK(a.hand == b.hand);
            CHECK(a.note == b.note);
            CHECK(a.primary == b.primary);
            worst_time_s = std::max(worst_time_s, std::fabs(a.time_s - b.time_s));
            worst_force = std::max(worst_force, std::fabs(a.force_n / b.force_n - 1));
        }
        WARN(tp_hand_name((tp_hand)h)
             << " alone: " << expected.size() << " contacts, onsets " << 1e6 * worst_time_s
             << " us and peak forces " << 100 * worst_force << " % from the two-hand run's");
        CHECK(worst_time_s < 0.0005);
        CHECK(worst_force < 0.02);
        CHECK(alone.range_m[1 - h] < 1e-6);
    }
}

TEST_CASE("the two hands simulated on two threads at once give the same events as in turn")
{
    score_file file("data/scores/fig8-mixed.score");
    run_result in_turn[TP_HAND_COUNT], at_once[TP_HAND_COUNT];
    tp_simulation *sims[TP_HAND_COUNT];
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        play_one_hand(file.score, (tp_hand)h, &in_turn[h]);
        sims[h] = one_hand(file.score, (tp_hand)h);
    }
    std::thread left(step_to_end, sims[TP_LEFT], &at_once[TP_LEFT]);
    step_to_end(sims[TP_RIGHT], &at_once[TP_RIGHT]);
    left.join();
    for (int h = 0; h < TP_HAND_COUNT; h++)
        tp_simulation_free(sims[h]);
    for (int h = 0; h < TP_HAND_COUNT; h++) {
        REQUIRE(!in_turn[h].events.empty());
        REQUIRE(at_once[h].events.size() == in_turn[h].events.size());
        for (size_t i = 0; i < in_turn[h].events.size(); i++) {
            const tp_impact &x = in_turn[h].events[i].impact, &y = at_once[h].events[i].impact;
            CHECK(x.time_s == y.time_s);
            CHECK(x.note == y.note);
            CHECK(x.velocity_mps == y.velocity_mps);
            CHECK(x.force_n == y.force_n);
            CHECK(x.impulse_ns == y.impulse_ns);
        }
    }
}

TEST_CASE("a physics step allocates nothing: not for contacts, live hits or events")
{
    {
        allocation_counter probe; /* the counter sees the libraries' heap calls */
        score_file heard("data/scores/fig6-legato.score");
        CHECK(probe.calls() > 0);
    }
    score_file file("data/scores/demo.score");
    tp_simulation *sim = new_simulation();
    tp_error err;
    REQUIRE(tp_simulation_play_score(sim, &file.score, 0.0, &err) == 0);
    tp_hit hit{TP_LEFT, TP_ACCENT, TP_RIM, TP_FF, 90.0, -1.0, 1};
    REQUIRE(tp_simulation_hit(sim, &hit, nullptr, &err) == 0);
    run_result r;
    r.contacts.reserve(100000);
    long steps = 0, calls = 0;
    {
        allocation_counter counter;
        while (tp_simulation_time_s(sim) < tp_simulation_score_end_s(sim)) {
            tp_simulation_step(sim);
            tp_event event;
            while (tp_simulation_next_event(sim, &event))
                r.contacts.push_back(event.impact);
            steps++;
        }
        calls = counter.calls();
    }
    WARN(steps << " steps with " << r.contacts.size() << " events: " << calls
               << " heap calls in the engine");
    CHECK(r.contacts.size() > 20);
    CHECK(calls == 0);
    tp_simulation_free(sim);
}

TEST_CASE("a hand mask with no hand or an unknown one is refused")
{
    tp_simulation_config config;
    tp_simulation_config_default(&config, &shipped_database());
    tp_error err;
    config.hand_mask = 0;
    CHECK(tp_simulation_new(&config, &err) == nullptr);
    CHECK(std::string(err.msg).find("hand mask") != std::string::npos);
    config.hand_mask = 4;
    CHECK(tp_simulation_new(&config, &err) == nullptr);
}

TEST_CASE("strokes of one hand at the shortest interval the rule allows strike like an "
          "isolated stroke, on time and on their spot")
{
    /* The playable-stroke rule (planner.h) on the physics: four strokes of
     * the right hand, each at the shortest interval after the one before. */
    tp_planner *planner = tp_planner_new(&shipped_database(), 0, TP_GERMAN, 0.33);
    double worst_force = 0, worst_ms = 0, worst_r = 0;
    for (tp_variation v : {TP_LEGATO, TP_ACCENT, TP_STACCATO})
        for (tp_dynamic d : {TP_PP, TP_FF}) {
            tp_stroke stroke{};
            stroke.hand = TP_RIGHT;
            stroke.unit =
                tp_gesture_db_find(&shipped_database(), TP_GERMAN, v, TP_ONE_THIRD, 0);
            stroke.tempo_bpm = 90;
            stroke.dynamic = d;
            double gap_s = tp_planner_shortest_gap_s(planner, &stroke, &stroke);
            std::ostringstream close, alone;
            close << "tempo 90\n";
            for (int i = 0; i < 3; i++)
                close << "R " << tp_variation_name(v) << " one_third " << tp_dynamic_name(d)
                      << " " << (gap_s + 0.001) * 1.5 << "\n";
            close << "R " << tp_variation_name(v) << " one_third " << tp_dynamic_name(d)
                  << " 4\n";
            alone << "tempo 90\nR " << tp_variation_name(v) << " one_third "
                  << tp_dynamic_name(d) << " 4\n";
            score_text four(close.str()), one(alone.str());
            tp_simulation *sim = new_simulation();
            run_result isolated = play(sim, one.score);
            tp_simulation_free(sim);
            sim = new_simulation();
            run_result r = play(sim, four.score);
            tp_simulation_free(sim);
            INFO(tp_variation_name(v)
                 << " " << tp_dynamic_name(d) << " every " << gap_s << " s");
            REQUIRE(isolated.primaries[0].time_s >= 0);
            CHECK(r.watchdogs == 0);
            for (int n = 0; n < 4; n++) {
                const tp_impact &p = r.primaries[n];
                REQUIRE(p.time_s >= 0);
                double force = p.force_n / isolated.primaries[0].force_n - 1;
                double error_ms = 1000 * std::fabs(p.time_s - four.score.notes[n].onset_s);
                double off_r = std::fabs(p.r - tp_location_radius(TP_ONE_THIRD));
                CHECK(std::fabs(force) <= 0.10);
                CHECK(error_ms <= 2.0);
                CHECK(off_r <= 0.05);
                worst_force = std::fmax(worst_force, std::fabs(force));
                worst_ms = std::fmax(worst_ms, error_ms);
                worst_r = std::fmax(worst_r, off_r);
            }
        }
    WARN("strokes at the shortest interval: forces within "
         << 100 * worst_force << " % of an isolated stroke's, " << worst_ms << " ms, "
         << worst_r << " r/a off their spot");
    tp_planner_free(planner);
}

/* A passage on the standard four drums: every beat on the drum beside the
 * last (drums 1 2 3 4 3 2 ...) or between the outer two (1 4 1 4 ...), the
 * hands alternating. */
/* A passage on the standard four, hands alternating from the left: slots
 * counted from the player's left (the german setup's places mirrored). */
static std::string four_drum_passage(const char *who, tp_grip grip, const char *setup,
                                     int tempo_bpm, const std::vector<int> &slots)
{
    std::string text = std::string("performer ") + who + "\ngrip " + tp_grip_name(grip) +
                       "\ndrums 32:D2 29:F2 26:A2 23:D3\nsetup " + setup + "\ntempo " +
                       std::to_string(tempo_bpm) + "\n";
    const bool german = std::string(setup) == "german";
    for (size_t i = 0; i < slots.size(); i++)
        text += std::string(i % 2 ? "R" : "L") + " legato one_third mf @" +
                std::to_string(german ? 5 - slots[i] : slots[i]) + "\n";
    return text;
}

struct four_drum_figures {
    double rms_s = 0, worst_s = 0, worst_r = 0, needed_rps = 0;
    int wrong_drum = 0, missing = 0, watchdogs = 0;
};

static four_drum_figures play_four_drums(const std::string &text)
{
    score_text passage(text);
    tp_simulation *sim = new_simulation();
    run_result r = play(sim, passage.score);
    tp_simulation_free(sim);
    four_drum_figures out;
    out.watchdogs = r.watchdogs;
    /* the torso's fastest turn the passage asks for, as planned */
    tp_planner *planner = tp_planner_new(&shipped_database(), passage.score.notes[0].performer,
                                         passage.score.notes[0].grip, TP_DEFAULT_DRUM_RADIUS_M);
    tp_planner_use_set(planner, &passage.score.set);
    tp_error err;
    REQUIRE(tp_planner_add_score(planner, &passage.score, nullptr, &err) == 0);
    out.needed_rps = tp_planner_needed_turn_rps(planner);
    tp_planner_free(planner);
    for (int n = 0; n < passage.score.note_count; n++) {
        const tp_impact &hit = r.primaries[n];
        if (hit.time_s < 0) {
            out.missing++;
            continue;
        }
        out.wrong_drum += hit.drum != passage.score.notes[n].drum + 1;
        out.worst_r =
            std::max(out.worst_r,
                     std::fabs(hit.r - tp_location_radius(passage.score.notes[n].location)));
    }
    if (out.missing == 0)
        onset_errors(passage.score, r, &out.rms_s, &out.worst_s);
    return out;
}

static void check_four_drums(const char *who, tp_grip grip)
{
    const struct {
        const char *name;
        int tempo_bpm;
        std::vector<int> drums;
    } passages[] = {
        /* the left hand on the left drum of each pair, the right on the right,
         * the pair moving across the set and back */
        {"adjacent drums at 120 bpm", 120, {1, 2, 1, 2, 2, 3, 2, 3, 3, 4,
                                            3, 4, 2, 3, 2, 3, 1, 2, 1, 2}},
        /* the left hand on the leftmost drum, the right on the rightmost */
        {"outer drums at 60 bpm", 60, {1, 4, 1, 4, 1, 4, 1, 4}},
    };
    for (const char *setup : {"american", "german"})
        for (const auto &p : passages) {
            four_drum_figures f =
                play_four_drums(four_drum_passage(who, grip, setup, p.tempo_bpm, p.drums));
            INFO(who << " " << tp_grip_name(grip) << " " << setup << " " << p.name);
            WARN("four drums, " << p.name << ", " << setup << ", " << who << " "
                                << tp_grip_name(grip) << ": turn asked " << f.needed_rps
                                << " rad/s at peak, " << f.missing << " missing, "
                                << f.wrong_drum << " on another drum, largest r/a error "
                                << f.worst_r << ", onset RMS " << 1000 * f.rms_s << " ms, max "
                                << 1000 * f.worst_s << " ms, " << f.watchdogs
                                << " watchdog resets");
            CHECK(f.missing == 0);
            CHECK(f.wrong_drum == 0);
            CHECK(f.worst_r <= 0.05);
            CHECK(f.rms_s <= 0.002);
            CHECK(f.worst_s <= 0.005);
            CHECK(f.watchdogs == 0);
        }
}

/* Every primary on its drum, r/a within 0.05 of the location's, onsets
 * within 2 ms RMS and 5 ms at worst, no reset: for every performer, grip and
 * setup (the figures, and the peak turn each passage asks for, are printed). */
TEST_CASE("the torso carries every performer's strokes to every drum of the standard four")
{
    for_each_player([](const char *who, tp_grip grip) { check_four_drums(who, grip); });
}

/* Double stops on each pair of adjacent drums of the standard four, each
 * followed by the two hands' single strokes on the same drums, at 60 bpm,
 * in both setups: both arms on one torso (the daemon's simulation). Every
 * entry's primary on its drum and hand, r/a within 0.05 of the location's,
 * onsets within 2 ms, the two hands of a double stop within 2 ms of each
 * other, and each of its strokes within 10 % of the force of the same
 * hand's single stroke on that drum at that dynamic; no reset. */
static void check_double_stops(const char *who, tp_grip grip, double *worst_apart_s,
                               double *worst_force, double *worst_r)
{
    for (const char *setup : {"american", "german"}) {
        const bool german = std::string(setup) == "german";
        std::string text = std::string("performer ") + who + "\ngrip " + tp_grip_name(grip) +
                           "\ndrums 32:D2 29:F2 26:A2 23:D3\nsetup " + setup + "\ntempo 60\n";
        for (int left = 1; left <= 3; left++)
            for (const char *dynamic : {"f", "p"}) {
                int l = german ? 5 - left : left, r = german ? 4 - left : left + 1;
                text += std::string("both legato one_third ") + dynamic + " @" +
                        std::to_string(l) + "+@" + std::to_string(r) + "\n";
                text += std::string("L legato one_third ") + dynamic + " @" +
                        std::to_string(l) + "\nR legato one_third " + dynamic + " @" +
                        std::to_string(r) + "\n";
            }
        score_text passage(text);
        tp_simulation *sim = new_simulation();
        run_result run = play(sim, passage.score);
        tp_simulation_free(sim);
        INFO(who << " " << tp_grip_name(grip) << " " << setup);
        CHECK(run.watchdogs == 0);
        /* the primary of each entry: by note and hand */
        std::map<std::pair<int, int>, tp_impact> hit;
        for (const tp_impact &c : run.contacts)
            if (c.primary && c.note >= 0 && !hit.count({c.note, c.hand}))
                hit[{c.note, c.hand}] = c;
        const tp_score &score = passage.score;
        for (int i = 0; i < score.note_count; i++) {
            const tp_score_note &n = score.notes[i];
            INFO("note " << n.index << " " << tp_hand_name(n.hand));
            auto found = hit.find({n.index, n.hand});
            REQUIRE(found != hit.end());
            const tp_impact &c = found->second;
            CHECK(c.drum == n.drum + 1);
            CHECK(std::fabs(c.time_s - n.onset_s) <= 0.002);
            double off_r = std::fabs(c.r - tp_location_radius(n.location));
            CHECK(off_r <= 0.05);
            *worst_r = std::max(*worst_r, off_r);
        }
        /* notes come in threes (four entries): the double stop, then L and R alone */
        for (int k = 0; k + 2 < score.note_count; k += 4) {
            int stop = score.notes[k].index;
            REQUIRE(score.notes[k + 1].index == stop);
            const tp_impact &l = hit[{stop, TP_LEFT}], &r = hit[{stop, TP_RIGHT}];
            double apart_s = std::fabs(l.time_s - r.time_s);
            CHECK(apart_s <= 0.002);
            *worst_apart_s = std::max(*worst_apart_s, apart_s);
            for (int h = 0; h < TP_HAND_COUNT; h++) {
                const tp_impact &alone = hit[{stop + 1 + h, h}], &both = h ? r : l;
                REQUIRE(alone.drum == both.drum);
                double force = std::fabs(both.force_n / alone.force_n - 1);
                CHECK(force <= 0.10);
                *worst_force = std::max(*worst_force, force);
            }
        }
    }
}

TEST_CASE("a double stop on two drums strikes both at once, each hand on its drum, at the "
          "force of a single stroke")
{
    double apart_s = 0, force = 0, off_r = 0;
    for_each_player([&](const char *who, tp_grip grip) {
        check_double_stops(who, grip, &apart_s, &force, &off_r);
    });
    WARN("double stops on adjacent drums of the standard four: the two hands at most "
         << 1000 * apart_s << " ms apart, forces within " << 100 * force
         << " % of single strokes, r/a within " << off_r);
}

/* Steps sim until until_s; the primary contacts and the right tip's lowest
 * and final heights meanwhile. */
static std::vector<tp_impact> step_live(tp_simulation *sim, double until_s, double *final_z_m)
{
    run_result r;
    std::vector<tp_impact> primaries = step_until(sim, until_s, r);
    double left[3], right[3];
    tp_simulation_tips(sim, left, right);
    *final_z_m = right[2];
    return primaries;
}

TEST_CASE("in the ready stance a live hit is only the downstroke and lands when planned at its "
          "dynamic's speed; the stick goes back up")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    REQUIRE(tp_simulation_prepare_live(sim, &err) == 0);
    double z_m = 0, rest_z_m = 0;
    step_live(sim, 0.5, &rest_z_m);
    const tp_dynamic dynamics[] = {TP_MF, TP_PP, TP_FF, TP_MF};
    double speed_full[TP_DYNAMIC_COUNT] = {0};
    for (tp_dynamic dynamic : dynamics) {
        INFO(tp_dynamic_name(dynamic));
        double full_s = tp_simulation_hit_latency_s(sim, TP_LEGATO, dynamic, 90.0);
        tp_hit hit = {TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, dynamic, 90.0, -1.0, 1};
        double planned_s = 0;
        if (speed_full[dynamic] == 0) {
            REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
            std::vector<tp_impact> p = step_live(sim, planned_s + 1.0, &z_m);
            REQUIRE(p.size() == 1);
            speed_full[dynamic] = p[0].velocity_mps;
        }
        REQUIRE(tp_simulation_set_stance(sim, 1, TP_LEGATO, TP_ONE_THIRD, dynamic, 90.0,
                                         &err) == 0);
        double stance_z_m = 0;
        step_live(sim, tp_simulation_time_s(sim) + 1.0, &stance_z_m);
        CHECK(stance_z_m > rest_z_m + 0.005);
        double ready_s = tp_simulation_hit_latency_s(sim, TP_LEGATO, dynamic, 90.0);
        WARN("ready stance " << tp_dynamic_name(dynamic) << ": tip at " << 100 * stance_z_m
                             << " cm (ready pose " << 100 * rest_z_m << " cm), latency "
                             << 1000 * ready_s << " ms (" << 1000 * full_s << " ms without)");
        CHECK(ready_s < 0.25 * full_s);
        for (int n = 0; n < 3; n++) {
            hit.hand = n % 2 ? TP_LEFT : TP_RIGHT;
            REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
            CHECK(planned_s == Approx(tp_simulation_time_s(sim) + ready_s));
            std::vector<tp_impact> p = step_live(sim, planned_s + 1.0, &z_m);
            REQUIRE(p.size() == 1);
            CHECK(std::fabs(p[0].time_s - planned_s) < 0.003);
            CHECK(p[0].velocity_mps == Approx(speed_full[dynamic]).epsilon(0.15));
            CHECK(std::fabs(z_m - stance_z_m) < 0.01);
        }
    }
    REQUIRE(tp_simulation_set_stance(sim, 0, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, &err) == 0);
    step_live(sim, tp_simulation_time_s(sim) + 1.0, &z_m);
    CHECK(std::fabs(z_m - rest_z_m) < 0.005);
    tp_simulation_free(sim);
}

TEST_CASE("live roll strokes at a rate strike evenly, hands alternating, numbered; a cancelled "
          "one is not played and the one in flight still lands")
{
    tp_simulation *sim = new_simulation();
    tp_error err;
    const double rate_hz = tp_roll_rate_hz(150.0);
    const int count = 12, cancel_from = 10;
    tp_hit hit = {TP_RIGHT, TP_ROLL, TP_ONE_THIRD, TP_MF, 90.0, -1.0, 0};
    double planned_s = 0;
    CHECK(tp_simulation_hit(sim, &hit, &planned_s, &err) != 0); /* a roll stroke needs a rate */
    hit.variation = TP_LEGATO;
    hit.rate_hz = rate_hz;
    CHECK(tp_simulation_hit(sim, &hit, &planned_s, &err) != 0); /* and only it has one */
    hit.variation = TP_ROLL;
    const double first_s = tp_simulation_time_s(sim) + 1.0;
    for (int k = 0; k < count; k++) {
        hit.hand = k % 2 ? TP_LEFT : TP_RIGHT;
        hit.impact_s = first_s + k / rate_hz;
        hit.id = 100 + k;
        hit.stroke = k;
        REQUIRE(tp_simulation_hit(sim, &hit, &planned_s, &err) == 0);
        CHECK(planned_s == Approx(hit.impact_s).margin(1e-9));
    }
    run_result r;
    const double cancel_at_s = first_s + (cancel_from - 1) / rate_hz - 0.03;
    while (tp_simulation_time_s(sim) < cancel_at_s) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    for (int k = cancel_from; k < count; k++)
        CHECK(tp_simulation_cancel_hit(sim, 100 + k) == 1);
    CHECK(tp_simulation_cancel_hit(sim, 100 + cancel_from) == 0);
    while (tp_simulation_time_s(sim) < first_s + count / rate_hz + 0.5) {
        tp_simulation_step(sim);
        take_events(sim, r);
    }
    std::vector<double> onsets, forces;
    for (const tp_impact &c : r.contacts) {
        if (!c.primary)
            continue;
        int k = c.hit - 100;
        REQUIRE(k == (int)onsets.size());
        CHECK(c.stroke == k);
        CHECK(c.hand == (k % 2 ? TP_LEFT : TP_RIGHT));
        onsets.push_back(c.time_s);
        forces.push_back(c.force_n);
    }
    CHECK(onsets.size() == (size_t)cancel_from);
    std::vector<double> gaps;
    for (size_t i = 1; i < onsets.size(); i++)
        gaps.push_back(onsets[i] - onsets[i - 1]);
    CHECK(coefficient_of_variation(gaps) <= 0.08);
    CHECK(coefficient_of_variation(forces) <= 0.08);
    for (const tp_event &e : r.events)
        CHECK(e.kind != TP_EVENT_HIT_UNPLAYED);
    CHECK(tp_simulation_live_pending(sim) == 0);
    tp_simulation_free(sim);
}

TEST_CASE("a live hit on a drum across the set waits for the torso's turn, and a timetagged "
          "one due before it can turn is refused")
{
    score_text four("drums 32:D2 29:F2 26:A2 23:D3\nR legato one_third\n");
    tp_simulation *sim = new_simulation();
    tp_simulation_use_set(sim, &four.score.set);
    tp_error err;
    REQUIRE(tp_simulation_prepare_live(sim, &err) == 0);
    run_result r;
    step_until(sim, 0.5, r);
    /* the right hand on the 23-inch drum, on its side */
    tp_hit low{TP_RIGHT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, -1.0, 1, 3, 0.0, 0.0, 0, 0.0};
    double low_s = 0;
    REQUIRE(tp_simulation_hit(sim, &low, &low_s, &err) == 0);
    /* the left hand on the 32-inch drum, across the set, 50 ms after */
    tp_hit high{TP_LEFT, TP_LEGATO, TP_ONE_THIRD, TP_MF, 90.0, low_s + 0.05,
                2,       0,         0.0,          0.0,   0,    0.0};
    CHECK(tp_simulation_hit(sim, &high, nullptr, &err) == -1);
    CHECK_THAT(std::string(err.msg),
               Catch::Contains("before the torso can have turned to drum 1"));
    high.impact_s = -1.0;
    double high_s = 0;
    REQUIRE(tp_simulation_hit(sim, &high, &high_s, &err) == 0);
    WARN("the 32-inch drum's hit lands " << 1000 * (high_s - low_s)
                                         << " ms after the 23-inch's");
    CHECK(high_s - low_s > 0.3);
    std::vector<tp_impact> primaries = step_until(sim, high_s + 0.3, r);
    REQUIRE(primaries.size() == 2);
    CHECK(primaries[0].drum == 4);
    CHECK(primaries[1].drum == 1);
    for (const tp_impact &p : primaries)
        WARN("drum " << p.drum << ": " << 1000 * (p.time_s - (p.drum == 4 ? low_s : high_s))
                     << " ms from its plan, r/a " << p.r);
    /* a live stroke's lead is measured on a still torso: within 5 ms */
    CHECK(std::fabs(primaries[0].time_s - low_s) < 0.005);
    CHECK(std::fabs(primaries[1].time_s - high_s) < 0.005);
    CHECK(std::fabs(primaries[0].r - 0.667) < 0.05);
    CHECK(std::fabs(primaries[1].r - 0.667) < 0.05);
    CHECK(r.watchdogs == 0);
    tp_simulation_free(sim);
}
