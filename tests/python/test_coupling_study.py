"""The coupling study (tools/coupling_study.py): 1 cm3 left in chamber A, the piston on its
stop, the valve fully open, a 1e-4 s communication step. The plain pressure/flow coupling
in the Jacobi order goes unstable and the importer is told so by both FMUs (the
cylinder's and the valve's fmi2Warning through the logger, naming the port and the
remedy); in the Gauss-Seidel order (the new pressures set before the valve's flows are
read) the same system stays stable and silent, close to the monolith; with a fifth of the
chamber both orders fail and both say so. TLM lines keep it stable and agree with the
monolithic reference of the same system (the lines' oil lumped into the chambers); the
monoliths of the 1 cm3 and the 0.2 cm3 systems show the physics has no such oscillation,
so it is the coupling's."""
import pytest

import coupling_study
import cosim


@pytest.fixture(scope="module")
def study(fmu, cylinder_fmu):
    return coupling_study.study(stop=0.03)


def test_the_plain_coupling_goes_unstable_and_says_so_to_the_importer(study):
    f = study["figures"]["plain"]
    # Swinging between the vapour floor and far above any working pressure.
    assert f["p_A_min_bar"] < 1.0 and f["p_A_max_bar"] > 300.0, f
    warnings = [m for i, s, m in study["plain_log"] if i == "cylinder" and s == cosim.WARNING]
    assert len(warnings) >= 20, f
    assert all("chamber A" in m and "unstable" in m for m in warnings), warnings[:2]
    assert any("port_mode = 1" in m for m in warnings), "the remedy is named"
    # It is the coupling, not the physics: the monolith of the same 1 cm3 system stays
    # within the working range, and the plain run departs from it by far more than 1 %.
    mono = study["figures"]["monolith_1cm3"]
    assert 100.0 < mono["p_A_min_bar"] and mono["p_A_max_bar"] < 150.0, mono
    assert f["p_A_deviation_from_monolith_bar"] > 100.0, f
    # The valve sees the same oscillation in its pressure input and says so with its own
    # figures: the least volume this step needs, far above the 1 cm3 there is.
    valve = [m for i, s, m in study["plain_log"] if i == "valve" and s == cosim.WARNING]
    assert len(valve) >= 20, f
    assert all("p_A" in m and "unstable" in m for m in valve), valve[:2]
    assert any("K beta h" in m and "port_mode = 1" in m for m in valve), valve[:2]


def test_the_gauss_seidel_order_keeps_the_same_system_stable_and_silent(study):
    f = study["figures"]["plain_gauss_seidel"]
    assert f["warnings"] == 0 and f["valve_warnings"] == 0 and f["discards"] == 0, study["plain_gauss_seidel_log"][:3]
    mono = study["figures"]["monolith_1cm3"]
    assert mono["p_A_min_bar"] - 1.0 < f["p_A_min_bar"] and f["p_A_max_bar"] < mono["p_A_max_bar"] + 5.0, (f, mono)
    # Close to the monolith (the one-step lag remains): within 10 bar of the 106-139 bar.
    assert f["p_A_deviation_from_monolith_bar"] < 10.0, f


def test_a_smaller_chamber_fails_in_both_orders_and_both_fmus_say_so(study):
    mono = study["figures"]["monolith_tiny"]
    assert 100.0 < mono["p_A_min_bar"] and mono["p_A_max_bar"] < 150.0, mono
    for order in ("jacobi", "gauss_seidel"):
        f = study["figures"][f"tiny_{order}"]
        assert f["p_A_min_bar"] < 1.0 and f["p_A_max_bar"] > 300.0, (order, f)
        assert f["warnings"] >= 20 and f["valve_warnings"] >= 20, (order, f)
        assert f["p_A_deviation_from_monolith_bar"] > 100.0, (order, f)


def test_tlm_lines_are_stable_silent_and_agree_with_their_monolith(study):
    f = study["figures"]["tlm"]
    assert f["warnings"] == 0 and f["discards"] == 0, study["tlm_log"][:3]
    assert 100.0 < f["p_A_min_bar"] and f["p_A_max_bar"] < 150.0, f
    # The lines' wave dynamics are not a lumped volume during the first millisecond's
    # transient; over the run the two agree to a fraction of a percent of the travel and
    # about a bar RMS.
    assert f["x_p_deviation_from_lumped_monolith_of_travel"] < 0.01, f
    assert f["p_A_rms_deviation_bar"] < 2.0, f
    assert study["figures"]["monolith_lumped_travel_m"] > 0.005
