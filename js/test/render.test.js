import { test } from "node:test";
import assert from "node:assert/strict";
import { linePlotSvg, weightsSvg } from "../src/core/render.js";

const ticks = (svg) => [...svg.matchAll(/text-anchor="end" fill="#444">([^<]*)</g)].map((m) => m[1]);

test("the weights plot at w = 0 has a readable axis and never prints -0.00", () => {
  const svg = weightsSvg([new Float64Array(5), new Float64Array(5)]);
  const labels = ticks(svg);
  assert.ok(labels.includes("-0.05") && labels.includes("0.05"), labels.join(" "));
  assert.ok(!svg.includes(">-0.00<") && !svg.includes(">-0.0<"), labels.join(" "));
});

test("a small range gets three decimals, a rounded negative zero prints as 0", () => {
  const svg = linePlotSvg([{ label: "a", values: [-0.0001, 0.01], colour: "#000" }]);
  const labels = ticks(svg);
  assert.ok(labels.every((l) => l !== "-0.000" && l !== "-0.00"), labels.join(" "));
  assert.ok(labels.some((l) => /^-?\d\.\d{3}$/.test(l)), labels.join(" "));
});
