"""Writes docs/foxglove-layout.json, the Foxglove layout for fmcwtrack's live topics, with the
Foxglove SDK's layout classes: a 3D panel (point cloud coloured by velocity, track boxes,
truth), the range-Doppler image, a latency plot and the raw track rows.

    python3 tools/live/make_layout.py [OUT.json]
"""

from __future__ import annotations

import pathlib
import sys

import foxglove.layouts as L

OUT = pathlib.Path(__file__).resolve().parents[2] / "docs" / "foxglove-layout.json"


def layout() -> L.Layout:
    three = L.ThreeDeePanel(
        title="radar (x right, y forward)",
        config=L.ThreeDeeConfig(
            follow_tf="radar",
            topics={
                "/radar/points": L.BaseRendererPointCloudTopicSettings(
                    visible=True,
                    point_size=6,
                    color_mode="colormap",
                    color_field="velocity",
                    color_map="turbo",
                    min_value=-5,
                    max_value=5,
                ),
                "/radar/tracks": L.BaseRendererSceneUpdateTopicSettings(visible=True),
                "/radar/truth": L.BaseRendererSceneUpdateTopicSettings(visible=True),
            },
        ),
    )
    image = L.ImagePanel(
        title="range-Doppler",
        config=L.ImageConfig(image_mode=L.ImageModeConfig(image_topic="/radar/range_doppler")),
    )
    plot = L.PlotPanel(
        title="latency (ms)",
        config=L.PlotConfig(
            paths=[L.PlotSeries(value="/fmcwtrack/stats.latency_ms", label="latency ms")]
        ),
    )
    rows = L.RawMessagesPanel(
        title="track rows", config=L.RawMessagesConfig(topic_path="/fmcwtrack/tracks")
    )
    right = L.SplitContainer(
        direction="column",
        items=[
            L.SplitItem(proportion=1, content=image),
            L.SplitItem(proportion=1, content=plot),
            L.SplitItem(proportion=1, content=rows),
        ],
    )
    return L.Layout(
        content=L.SplitContainer(
            direction="row",
            items=[
                L.SplitItem(proportion=2, content=three),
                L.SplitItem(proportion=1, content=right),
            ],
        )
    )


def main() -> int:
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else OUT
    out.write_text(layout().to_json() + "\n")
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
