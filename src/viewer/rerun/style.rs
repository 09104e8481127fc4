//! Names, colours and widths of the Rerun series, from
//! [`crate::palette`]: the legend says what a curve is in words
//! (`dynamic w [m]`, `static w [m]`, `wheel 1 F [N]`), the dynamic deflection
//! is blue and the static one grey and thinner, wheel j (counted over the
//! traffic, as the 3-D force arrows are) has one colour in every plot, and in
//! a replay of several runs each run is one family of shades of its hue.

use crate::palette::{self, Rgb};
use crate::viewer::paths::series_name;
use ::rerun::SeriesLines;

/// A run's place in a replay: its index and the number of runs (`None`
/// for a live run).
pub type RunSlot = Option<(usize, usize)>;

/// Vehicle and local index of a contact path `vehicles/<i>/contacts/<q>/<j>`.
fn contact_of(path: &str) -> Option<(usize, &str, usize)> {
    let rest = path.strip_prefix("vehicles/")?;
    let mut parts = rest.split('/');
    let i = parts.next()?.parse().ok()?;
    if parts.next()? != "contacts" {
        return None;
    }
    let quantity = parts.next()?;
    let j = parts.next()?.parse().ok()?;
    Some((i, quantity, j))
}

/// The styling of the series at entity `path` (without any `runs/<name>/`
/// prefix) of field `field`; `first_wheel[i]` is vehicle i's first contact
/// in traffic order, `wheels` the number of contacts.
pub fn series_style(
    path: &str,
    field: &str,
    run: RunSlot,
    run_name: &str,
    first_wheel: &[usize],
    wheels: usize,
) -> SeriesLines {
    let suffix = if run.is_some_and(|(_, n)| n > 1) {
        format!(" — {run_name}")
    } else {
        String::new()
    };
    let hue = |live: Rgb| match run {
        Some((k, n)) if n > 1 => palette::run(k),
        _ => live,
    };
    let (name, color, width) = match path {
        "bridge/midspan/displacement" => {
            (format!("dynamic w [m]{suffix}"), hue(palette::DYNAMIC), 2.5)
        }
        "bridge/midspan/static_displacement" => (
            format!("static w [m]{suffix}"),
            match run {
                Some((k, n)) if n > 1 => palette::run(k).mix(0.45),
                _ => palette::STATIC,
            },
            1.5,
        ),
        _ if path.starts_with("vehicles/") && path.ends_with("/state/z_ddot/0") => {
            let i: usize = path
                .split('/')
                .nth(1)
                .and_then(|i| i.parse().ok())
                .unwrap_or(0);
            let color = match run {
                Some((k, n)) if n > 1 => palette::run_shade(k, i, first_wheel.len()),
                _ => palette::run(i),
            };
            (format!("vehicle {i} body [m/s²]{suffix}"), color, 1.5)
        }
        _ => match contact_of(path) {
            Some((i, quantity, j)) => {
                let c = first_wheel.get(i).copied().unwrap_or(0) + j;
                let color = match run {
                    Some((k, n)) if n > 1 => palette::run_shade(k, c, wheels),
                    _ => palette::wheel(c),
                };
                let who = if first_wheel.len() > 1 {
                    format!("v{i} wheel {j}")
                } else {
                    format!("wheel {j}")
                };
                let unit = series_name(field);
                let unit = unit.split_once(" [").map_or("", |(_, u)| u);
                let unit = if unit.is_empty() {
                    String::new()
                } else {
                    format!(" [{unit}")
                };
                let what = match quantity {
                    "force" => "F".to_owned(),
                    q => q.to_owned(),
                };
                (format!("{who} {what}{unit}{suffix}"), color, 2.0)
            }
            None => {
                let color = match run {
                    Some((k, n)) if n > 1 => Some(palette::run(k)),
                    _ => None,
                };
                let lines = SeriesLines::new()
                    .with_names([format!("{}{suffix}", series_name(field))])
                    .with_widths([1.5]);
                return match color {
                    Some(c) => lines.with_colors([c.rgba()]),
                    None => lines,
                };
            }
        },
    };
    SeriesLines::new()
        .with_names([name])
        .with_colors([color.rgba()])
        .with_widths([width])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_paths_name_vehicle_and_wheel() {
        assert_eq!(
            contact_of("vehicles/1/contacts/force/2"),
            Some((1, "force", 2))
        );
        assert_eq!(contact_of("vehicles/1/state/z/2"), None);
        assert_eq!(contact_of("bridge/midspan/displacement"), None);
    }
}
