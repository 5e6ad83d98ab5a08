"""`pure-courses list`: one line with a description per course, rider profile and scheme."""

from pure_courses.cli import main


def test_list_describes_courses_riders_and_schemes(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out.splitlines()
    section = None
    seen = {"Courses": 0, "Rider": 0, "Control": 0}
    for line in out:
        if not line.startswith("  "):
            section = line.split()[0]
            continue
        _name, _, description = line.strip().partition(" ")
        assert len(description.strip()) > 15, line  # every entry says what it is
        seen[section] += 1
    assert seen["Courses"] >= 10 and seen["Rider"] >= 5 and seen["Control"] == 6
    assert any(line.strip().startswith("mwcu-novice") and "wheelchair" in line for line in out)
    assert any(line.strip().startswith("hacs3") and "[nu_p, nu_i]" in line for line in out)
