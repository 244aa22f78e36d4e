"""Generated documentation: docs/parameters.md is the schemas, and every number has a unit."""
import numbers

from auv_afhsmc import paramdoc


def test_parameters_doc_is_generated_from_the_schemas_and_not_stale():
    assert paramdoc.DOC.is_file(), 'run python -m auv_afhsmc.paramdoc'
    assert paramdoc.DOC.read_text() == paramdoc.render(), \
        'docs/parameters.md is stale: run python -m auv_afhsmc.paramdoc'
    assert paramdoc.main(['--check']) == 0


def test_the_check_fails_on_a_stale_file(tmp_path):
    stale = tmp_path / 'parameters.md'
    stale.write_text(paramdoc.render().replace('`18.5`', '`18.6`', 1))
    assert paramdoc.main(['--check', '--out', str(stale)]) == 1
    assert paramdoc.main(['--check', '--out', str(tmp_path / 'missing.md')]) == 1


def test_every_numeric_parameter_states_its_unit_and_every_one_is_in_the_doc():
    text = paramdoc.render()
    for node, params in paramdoc.schemas().items():
        for name, p in params.items():
            values = p.default if isinstance(p.default, (list, tuple)) else [p.default]
            numeric = values and all(isinstance(v, numbers.Number) and not isinstance(v, bool)
                                     for v in values)
            if numeric:
                assert '[' in p.description and ']' in p.description, (node, name)
            if not name.startswith('model.'):
                assert f'| `{name}` |' in text, (node, name)


def test_the_guidance_has_about_20_parameters_each_with_its_reason_in_the_docs():
    """Issue 14: the guidance's parameters are few, each says in docs/controller.md why it
    remains, and the design constants are on docs/parameters.md but declared by no node."""
    from auv_afhsmc.core.config import node_schemas
    from auv_afhsmc.core.guidance.params import CONSTANTS, GuidanceParams, PARAMETERS
    names = [row[0] for row in PARAMETERS]
    assert len(names) <= 22, names
    assert set(GuidanceParams._fields) == set(names) | {row[0] for row in CONSTANTS}
    declared = {k[len('guidance.'):] for k in node_schemas()['controller']
                if k.startswith('guidance.')}
    assert declared == set(names)
    why = paramdoc.DOC.parent / 'controller.md'
    section = why.read_text().split("### The guidance's parameters")[1].split('\n### ')[0]
    for name in names:
        assert f'`{name}`' in section, name
    text = paramdoc.render()
    for name, value, desc in CONSTANTS:
        assert f'| `{name}` |' in text and '[' in desc, name
