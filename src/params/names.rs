//! Names a person got almost right: the "did you mean" of every place that takes a parameter's
//! name from outside (TOML keys, `.parm` names, `--vary`), and the hint that a name is the
//! parameter's other spelling (a MAVLink name where a file key belongs, or the other way).

use super::registry::{PARAMS, index_of, index_of_mav_name};

/// Edit distance (case-insensitive) up to which a name counts as a typo of another.
const TYPO_DISTANCE: usize = 3;

/// The candidate nearest to `name`, if it is near enough to be a typo of it.
fn nearest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    let name = name.to_ascii_lowercase();
    candidates
        .map(|c| (strsim::levenshtein(&name, &c.to_ascii_lowercase()), c))
        .min()
        .filter(|(d, _)| *d <= TYPO_DISTANCE)
        .map(|(_, c)| c)
}

fn did_you_mean(found: Option<&str>) -> String {
    found.map_or_else(String::new, |n| format!("; did you mean `{n}`?"))
}

/// For an unknown key in a TOML file: that it is a MAVLink name (`SIM_WIND_SPD`, alone or under
/// a section), else the nearest file key. Empty when nothing is close.
pub fn file_key_hint(key: &str) -> String {
    let last = key.rsplit('.').next().unwrap_or(key);
    if let Some(i) = index_of_mav_name(key).or_else(|| index_of_mav_name(last)) {
        let def = &PARAMS[i];
        return format!(
            "; {} is the MAVLink name of `{}` (a TOML file uses the key)",
            def.mav_name, def.key
        );
    }
    did_you_mean(nearest(key, PARAMS.iter().map(|p| p.key.name())))
}

/// For an unknown name in a `.parm` file: that it is a file key (`wind.speed_mps`), else the
/// nearest MAVLink name. Empty when nothing is close.
pub fn mav_name_hint(name: &str) -> String {
    if let Some(i) = index_of(name) {
        return format!(
            "; `{name}` is a file key: its MAVLink name is {}",
            PARAMS[i].mav_name
        );
    }
    did_you_mean(nearest(name, PARAMS.iter().map(|p| p.mav_name)))
}

/// For a name that may be either spelling (`--vary`): the nearest of all of them.
pub fn any_name_hint(name: &str) -> String {
    did_you_mean(nearest(
        name,
        PARAMS.iter().flat_map(|p| [p.mav_name, p.key.name()]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typos_get_the_nearest_name_of_their_kind() {
        assert_eq!(
            any_name_hint("SIM_WIND_SPEED"),
            "; did you mean `SIM_WIND_SPD`?"
        );
        assert_eq!(any_name_hint("XYZZY_PLUGH_FROB"), "");
        assert_eq!(
            mav_name_hint("sim_wind_spdd"),
            "; did you mean `SIM_WIND_SPD`?"
        );
        assert_eq!(
            file_key_hint("wind.sped_mps"),
            "; did you mean `wind.speed_mps`?"
        );
        assert_eq!(file_key_hint("nothing.like_it_at_all"), "");
    }

    #[test]
    fn the_other_spelling_is_named() {
        let want =
            "; SIM_WIND_SPD is the MAVLink name of `wind.speed_mps` (a TOML file uses the key)";
        assert_eq!(file_key_hint("SIM_WIND_SPD"), want);
        assert_eq!(file_key_hint("wind.SIM_WIND_SPD"), want);
        assert_eq!(
            mav_name_hint("wind.speed_mps"),
            "; `wind.speed_mps` is a file key: its MAVLink name is SIM_WIND_SPD"
        );
    }
}
