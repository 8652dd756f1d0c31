//! Regression cases found by the 10⁶ randomized run, each with the outcome it must keep:
//! a landing that passes every invariant of `run_case`, or a refusal for the stated reason.
//! A case that turns from one into the other fails.

mod generator_common;

use generator_common::{Case, Outcome, run_case};
use quadland_core::InfeasibleReason;

/// What a regression case must do.
#[derive(Debug, PartialEq)]
enum Expect {
    Lands,
    Refused(InfeasibleReason),
}

#[test]
fn regressions() {
    // The first two start inside the stopping distance (S < 0 before the landing starts),
    // which the generator refuses (an impact is accepted only after a mid-landing estimate
    // change). They once failed the plan/start consistency check, which `run_case` still
    // makes on a refusal: `plan_landing` must refuse for the same reason.
    let cases = [
        (
            Expect::Refused(InfeasibleReason::CannotStopAbovePlatform),
            Case {
                amp: 0.1612377376866102,
                freq_hz: 0.1819121655764715,
                phase: 2.3639986409398914,
                gap0: 0.2842546456384234,
                v0: -0.950084551370797,
                dt: 0.0035366708128359756,
                v_max: 2.34056331816047,
                a_min: -6.974720111364881,
                a_max: 1.0776992985225915,
            },
        ),
        (
            Expect::Refused(InfeasibleReason::CannotStopAbovePlatform),
            Case {
                amp: 0.16080685385601579,
                freq_hz: 0.3714033714225793,
                phase: 6.2025875967102575,
                gap0: 0.20160106898420685,
                v0: -0.42596685354150865,
                dt: 0.01115245850502045,
                v_max: 2.3637949696741303,
                a_min: -1.323812080824903,
                a_max: 1.3400159872861077,
            },
        ),
        // Plan missed an S crossing inside a 3 s Ω1 segment (end-point check only).
        (
            Expect::Lands,
            Case {
                amp: 0.4692077356282187,
                freq_hz: 0.33182417614190474,
                phase: 5.198225957018764,
                gap0: 0.26381911400121644,
                v0: 0.8492017744992207,
                dt: 0.016894148583415956,
                v_max: 0.998764036111678,
                a_min: -0.5891157738448815,
                a_max: 11.153649114687136,
            },
        ),
    ];
    for (expect, c) in &cases {
        let got = match run_case(c) {
            Ok(Outcome::Landed(_)) => Expect::Lands,
            Ok(Outcome::Skipped(r)) => Expect::Refused(r),
            Err(e) => panic!("{c:?}: {e}"),
        };
        assert_eq!(&got, expect, "{c:?}");
    }
}
