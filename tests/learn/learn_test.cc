// The learners: deep copies, mutation, evaluation leaving parameters alone, the
// centralised heads' targets, MARL's independence, and a learning smoke test.
#include <catch2/catch.hpp>
#include <cmath>

#include "agents/scripted.h"
#include "learn/approach.h"
#include "learn/centralised.h"
#include "learn/channel.h"
#include "learn/marl.h"
#include "learn/shared_dqn.h"
#include "learn/sharing.h"
#include "learn/stacked_allies.h"
#include "train/episode.h"

// Last: CHECK is Catch's, not c10's.
#include "support/catch_after_torch.h"

namespace forage {
namespace {

std::vector<float> Flat(const learn::QNet& net) {
  std::vector<float> out;
  for (const auto& p : net->parameters()) {
    const float* d = p.data_ptr<float>();
    out.insert(out.end(), d, d + p.numel());
  }
  return out;
}

learn::QNet MakeNet(std::uint64_t seed, int window = 21) {
  learn::QNetShape shape;
  shape.window = window;
  learn::QNet net(shape);
  Stream init(seed, "init");
  learn::InitParameters(net, init);
  return net;
}

Config SmallConfig(const std::string& approach) {
  Config c;
  c.run.approach = approach;
  c.world.env.size = 12;
  c.world.env.radius = 3;
  c.world.env.steps = 20;
  c.world.env.spawn_sigma = 1.2;
  c.dqn.warmup = 16;
  c.dqn.batch_size = 8;
  c.dqn.replay_capacity = 500;
  return c;
}

TEST_CASE("initial weights come from the run's stream, not torch's generator") {
  REQUIRE(Flat(MakeNet(1)) == Flat(MakeNet(1)));
  REQUIRE(Flat(MakeNet(1)) != Flat(MakeNet(2)));
  // Within PyTorch's default bound 1/sqrt(fan_in) for fc1 (fan_in 3200).
  auto net = MakeNet(3);
  const float bound = 1.0f / std::sqrt(3200.0f);
  REQUIRE(net->fc1->weight.abs().max().item<float>() <= bound);
  REQUIRE(net->fc1->weight.abs().max().item<float>() > 0.9f * bound);
}

TEST_CASE("a deep copy never aliases the leader's parameters") {
  auto leader = MakeNet(4);
  const auto before = Flat(leader);
  auto copy = learn::DeepCopy(leader);
  REQUIRE(Flat(copy) == before);
  auto lp = leader->parameters();
  auto cp = copy->parameters();
  REQUIRE(lp.size() == cp.size());
  for (size_t i = 0; i < lp.size(); ++i) REQUIRE(lp[i].data_ptr() != cp[i].data_ptr());
  {
    torch::NoGradGuard g;
    for (auto& p : cp) p.add_(1.0);
  }
  REQUIRE(Flat(leader) == before);
  // And a handle copied with = does alias: the reason DeepCopy exists.
  learn::QNet alias = leader;
  REQUIRE(alias->parameters()[0].data_ptr() == leader->parameters()[0].data_ptr());
}

TEST_CASE("mutation adds sigma * N(0,1) to every parameter") {
  auto net = MakeNet(5);
  const auto before = Flat(net);
  MutationParams m;
  m.sigma = 0.03;
  Stream s(0, "mutation");
  learn::Mutate(net, m, s);
  const auto after = Flat(net);
  double sum = 0, sum_sq = 0, sum_abs = 0;
  size_t changed = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const double d = static_cast<double>(after[i]) - before[i];
    sum += d;
    sum_sq += d * d;
    sum_abs += std::fabs(d);
    changed += d != 0;
  }
  const double n = static_cast<double>(before.size());
  REQUIRE(changed > 0.999 * n);
  REQUIRE(std::fabs(sum / n) < 0.001);
  REQUIRE(std::sqrt(sum_sq / n) == Approx(0.03).epsilon(0.01));
  // The mean absolute change of N(0, sigma) is sigma * sqrt(2/pi).
  REQUIRE(sum_abs / n == Approx(0.03 * std::sqrt(2.0 / M_PI)).epsilon(0.01));
}

TEST_CASE("relative mutation scales the noise by each tensor's mean absolute value") {
  auto net = MakeNet(6);
  auto w_before = net->fc1->weight.clone();
  MutationParams m;
  m.sigma = 0.1;
  m.mode = "relative";
  Stream s(0, "mutation");
  learn::Mutate(net, m, s);
  const double scale = 0.1 * w_before.abs().mean().item<double>();
  const double sd = (net->fc1->weight - w_before).std().item<double>();
  REQUIRE(sd == Approx(scale).epsilon(0.02));
}

TEST_CASE("sharing gives each ally its own mutated copy and leaves the leader alone") {
  Config c;
  learn::SharingTeam team(learn::TeamSettingsFor(c, 7), c.mutation);
  const auto leader_before = Flat(team.leader());
  team.EndLifetime(0);
  REQUIRE(Flat(team.leader()) == leader_before);
  REQUIRE(team.allies().size() == 4);
  std::vector<std::vector<float>> allies;
  for (const auto& a : team.allies()) {
    allies.push_back(Flat(a));
    REQUIRE(a->parameters()[0].data_ptr() != team.leader()->parameters()[0].data_ptr());
    double sq = 0;
    for (size_t i = 0; i < leader_before.size(); ++i) {
      const double d = allies.back()[i] - leader_before[i];
      sq += d * d;
    }
    REQUIRE(std::sqrt(sq / leader_before.size()) == Approx(c.mutation.sigma).epsilon(0.02));
  }
  REQUIRE(allies[0] != allies[1]);
  REQUIRE(team.cost().sharings == 1);
  REQUIRE(team.cost().bytes_shared == 4 * team.cost().params_per_copy * 4);
}

TEST_CASE("batched ally inference agrees with each network's own forward pass") {
  std::vector<learn::QNet> nets;
  for (int i = 0; i < 4; ++i) nets.push_back(MakeNet(10 + i));
  learn::StackedAllies stacked;
  stacked.Stack(nets);
  Stream s(0, "obs");
  std::vector<float> obs(4 * 3 * 441);
  for (float& x : obs) x = s.Bernoulli(0.2) ? 1.f : 0.f;
  std::vector<float> batched(16);
  stacked.QValues(obs.data(), batched.data());
  for (int i = 0; i < 4; ++i) {
    float single[4];
    nets[i]->Infer(obs.data() + i * 3 * 441, single);
    torch::NoGradGuard g;
    auto autograd = nets[i]->forward(torch::from_blob(obs.data() + i * 3 * 441, {1, 3, 21, 21}));
    for (int a = 0; a < 4; ++a) {
      REQUIRE(batched[i * 4 + a] == Approx(single[a]).margin(1e-5));
      REQUIRE(single[a] == Approx(autograd[0][a].item<float>()).margin(1e-5));
    }
  }
}

// Plays a few training episodes, then evaluation episodes, of `approach`.
std::string TrainThenEvaluate(const Config& c, std::string* after_eval) {
  World world(c.world);
  GreedyPolicy greedy(c.world.env.radius);
  auto learner = MakeTeamLearner(c, 3);
  EpisodePlayer player(c, world, *learner, greedy);
  WorldStreams train(3, "train"), eval(3, "eval");
  for (int lifetime = 0; lifetime < 2; ++lifetime) {
    for (int e = 0; e < 2; ++e) {
      world.Reset(learner->ActiveAllies(lifetime), e == 0, train.spawn, train.resources);
      player.Play(train, 0.5, true, nullptr, nullptr, e);
    }
    learner->EndLifetime(lifetime);
  }
  const std::string trained = learner->ParameterBytes();
  for (int e = 0; e < 3; ++e) {
    world.Reset(learner->ActiveAllies(2), false, eval.spawn, eval.resources);
    player.Play(eval, 0.0, false, nullptr, nullptr, e);
  }
  *after_eval = learner->ParameterBytes();
  return trained;
}

TEST_CASE("evaluation leaves every parameter bitwise unchanged") {
  for (const char* approach : {"sharing", "marl", "centralised", "shared-dqn"}) {
    INFO(approach);
    Config c = SmallConfig(approach);
    std::string after;
    const std::string before = TrainThenEvaluate(c, &after);
    REQUIRE(!before.empty());
    REQUIRE(before == after);
  }
}

TEST_CASE("training changes the learners' parameters (the update is wired)") {
  for (const char* approach : {"sharing", "marl", "centralised", "shared-dqn"}) {
    INFO(approach);
    Config c = SmallConfig(approach);
    auto fresh = MakeTeamLearner(c, 3)->ParameterBytes();
    std::string after;
    const std::string trained = TrainThenEvaluate(c, &after);
    // sharing adds allies' networks after training; compare the leader's part.
    REQUIRE(trained.substr(0, fresh.size() / 2) != fresh.substr(0, fresh.size() / 2));
  }
}

TEST_CASE("one MARL learner's update leaves the other learners' parameters alone") {
  Config c = SmallConfig("marl");
  learn::MarlTeam team(learn::TeamSettingsFor(c, 1));
  World world(c.world);
  WorldStreams s(1, "train");
  world.Reset(4, true, s.spawn, s.resources);
  const int os = world.observation_size();
  std::vector<float> obs(5 * os, 0.f);
  std::vector<Action> actions(world.num_agents(), Action::kUp);
  std::vector<StepOutcome> outcomes(world.num_agents());
  outcomes[0].collected = true;
  outcomes[0].r_c = 1;
  for (int i = 0; i < 40; ++i) team.Record(world, obs.data(), actions, outcomes, obs.data());
  std::vector<std::vector<float>> before;
  for (int i = 0; i < 5; ++i) before.push_back(Flat(team.learner(i).online()));
  team.learner(2).Update();
  for (int i = 0; i < 5; ++i) {
    INFO("learner " << i);
    if (i == 2) {
      REQUIRE(Flat(team.learner(i).online()) != before[i]);
    } else {
      REQUIRE(Flat(team.learner(i).online()) == before[i]);
    }
  }
}

TEST_CASE("shared-dqn: every team agent's transition reaches the one replay memory") {
  Config c = SmallConfig("shared-dqn");
  learn::SharedDqnTeam team(learn::TeamSettingsFor(c, 1), learn::Capped(c, 5));
  World world(c.world);
  WorldStreams s(1, "train");
  world.Reset(4, true, s.spawn, s.resources);
  REQUIRE(world.team().size() == 5);
  const int os = world.observation_size();
  std::vector<float> obs(5 * os, 0.f);
  std::vector<Action> actions(world.num_agents(), Action::kUp);
  std::vector<StepOutcome> outcomes(world.num_agents());
  team.Record(world, obs.data(), actions, outcomes, obs.data());
  CHECK(team.learner().stored() == 5);
  for (int i = 1; i < 10; ++i) {
    team.Record(world, obs.data(), actions, outcomes, obs.data());
    team.Learn();
  }
  CHECK(team.learner().stored() == 50);
  // Updates go by environment steps: none before the warm-up's 16 transitions are in,
  // then one every update_every (4) steps.
  CHECK(team.cost().updates == 2);  // steps 4 and 8 (steps 1..9 called Learn)
}

TEST_CASE("each centralised head learns from its own agent's reward") {
  // Two heads, discount 0: the TD target of head h is the reward of agent h alone.
  learn::QNetShape shape;
  shape.in_channels = 6;
  shape.heads = 2;
  shape.window = 7;
  DqnParams p;
  p.discount = 0;
  p.batch_size = 16;
  p.warmup = 16;
  p.learning_rate = 0.003;
  learn::DqnLearner learner(shape, p, 0, 0);
  std::vector<float> obs(6 * 49, 0.f);
  for (int i = 0; i < 49; i += 3) obs[i] = 1.f;
  const std::int64_t actions[2] = {1, 3};  // head 0 took down, head 1 right
  const float rewards[2] = {1.0f, -0.5f};
  for (int i = 0; i < 64; ++i) learner.Add(obs.data(), actions, rewards, obs.data());
  for (int i = 0; i < 400; ++i) learner.Update();
  float q[8];
  learner.QValues(obs.data(), q);
  REQUIRE(q[0 * 4 + 1] == Approx(1.0).margin(0.05));
  REQUIRE(q[1 * 4 + 3] == Approx(-0.5).margin(0.05));
}

TEST_CASE("epsilon schedules") {
  EpsilonParams e;
  REQUIRE(EpsilonAt(e, 0) == 1.0);
  REQUIRE(EpsilonAt(e, 1) == Approx(0.995));
  REQUIRE(EpsilonAt(e, 399) == Approx(std::pow(0.995, 399)));
  REQUIRE(EpsilonAt(e, 460) == Approx(0.1));  // the floor
  e.schedule = "exponential";
  REQUIRE(EpsilonAt(e, 1) == Approx(std::exp(-0.995)));
  REQUIRE(EpsilonAt(e, 3) == Approx(0.1));  // the literal formula floors within 3 episodes
}

TEST_CASE("a trained leader collects more than a random mover") {
  // A leader alone on a small dense grid with no adversaries: collecting is all there is.
  Config c;
  c.run.approach = "sharing";
  c.world.env.size = 9;
  c.world.env.radius = 3;
  c.world.env.steps = 25;
  c.world.env.density = 0.3;
  c.world.env.allies = 0;
  c.world.env.adversaries = 0;
  c.world.env.spawn_sigma = 1.5;
  c.dqn.warmup = 200;
  c.dqn.update_every = 1;
  c.dqn.batch_size = 32;
  c.dqn.target_update = 100;
  c.dqn.discount = 0.8;
  c.epsilon.decay = 0.97;
  World world(c.world);
  GreedyPolicy greedy(c.world.env.radius);
  auto learner = MakeTeamLearner(c, 11);
  EpisodePlayer player(c, world, *learner, greedy);
  WorldStreams train(11, "train");
  for (int e = 0; e < 150; ++e) {
    world.Reset(0, e == 0, train.spawn, train.resources);
    player.Play(train, EpsilonAt(c.epsilon, e), true, nullptr, nullptr, e);
  }
  // Same evaluation worlds for both: the trained greedy leader, and a random mover.
  auto evaluate = [&](bool random) {
    WorldStreams eval(99, "eval");
    Stream moves(99, "random");
    std::int64_t total = 0;
    std::vector<Action> a(1);
    std::vector<StepOutcome> o(1);
    for (int e = 0; e < 30; ++e) {
      world.Reset(0, false, eval.spawn, eval.resources);
      if (!random) {
        total += player.Play(eval, 0.0, false, nullptr, nullptr, e).team;
        continue;
      }
      for (int t = 0; t < c.world.env.steps; ++t) {
        a[0] = RandomAction(moves);
        world.Step(a, eval.contest, o);
        total += o[0].collected;
      }
    }
    return total;
  };
  const auto trained = evaluate(false);
  const auto random = evaluate(true);
  INFO("trained " << trained << " random " << random);
  REQUIRE(trained > 1.3 * random);
}


// --- Readings of the paper's open points -------------------------------------------------

TEST_CASE("dqn.optimizer: adam, sgd (plain steps) and rmsprop") {
  for (const std::string name : {"adam", "sgd", "rmsprop"}) {
    DqnParams p;
    p.optimizer = name;
    p.learning_rate = 0.25;
    auto w = torch::ones({3}, torch::requires_grad());
    auto opt = learn::MakeOptimizer(p, {w});
    CHECK((dynamic_cast<torch::optim::SGD*>(opt.get()) != nullptr) == (name == "sgd"));
    CHECK((dynamic_cast<torch::optim::RMSprop*>(opt.get()) != nullptr) == (name == "rmsprop"));
    CHECK((dynamic_cast<torch::optim::Adam*>(opt.get()) != nullptr) == (name == "adam"));
    w.sum().backward();  // gradient 1 everywhere
    opt->step();
    // SGD without momentum moves by exactly lr * grad; Adam's first step by lr; RMSprop's
    // by lr / sqrt(1 - alpha) = lr * 10.
    const double want = name == "sgd" ? 0.75 : name == "adam" ? 0.75 : 1.0 - 0.25 * 10.0;
    CHECK(w[0].item<double>() == Approx(want).epsilon(1e-5));
  }
}

TEST_CASE("mutation.probability: each scalar is perturbed with that probability") {
  const auto before = Flat(MakeNet(8));
  for (const double prob : {0.0, 0.3, 1.0}) {
    auto net = MakeNet(8);
    MutationParams m;
    m.sigma = 0.05;
    m.probability = prob;
    Stream s(0, "mutation");
    learn::Mutate(net, m, s);
    const auto after = Flat(net);
    size_t changed = 0;
    for (size_t i = 0; i < before.size(); ++i) changed += after[i] != before[i];
    const double share = static_cast<double>(changed) / before.size();
    INFO("probability " << prob << " share changed " << share);
    CHECK(share == Approx(prob).margin(0.01));
  }
  // 1 (SPEC) draws exactly as before the key existed: one normal per scalar.
  auto net = MakeNet(8);
  MutationParams m;
  Stream s(0, "mutation"), manual(0, "mutation");
  learn::Mutate(net, m, s);
  CHECK(Flat(net)[0] == static_cast<float>(before[0] + static_cast<float>(m.sigma * manual.Normal())));
}

TEST_CASE("mutation.lineage: persistent keeps each ally's noise across sharings") {
  for (const std::string lineage : {"fresh", "persistent"}) {
    Config c;
    c.mutation.lineage = lineage;
    learn::SharingTeam team(learn::TeamSettingsFor(c, 7), c.mutation);
    const auto leader = Flat(team.leader());
    team.EndLifetime(0);
    std::vector<std::vector<float>> first;
    for (const auto& a : team.allies()) first.push_back(Flat(a));
    team.EndLifetime(1);  // the leader has not changed: only the noise can differ
    REQUIRE(Flat(team.leader()) == leader);
    for (size_t i = 0; i < first.size(); ++i) {
      INFO(lineage << " ally " << i);
      CHECK((Flat(team.allies()[i]) == first[i]) == (lineage == "persistent"));
    }
    CHECK(first[0] != first[1]);  // allies are different individuals either way
  }
}

// --- model sharing's channel ([channel], learn/channel.h) ---------------------------------

TEST_CASE("channel: fp16 and int8 round trips stay within their error bounds") {
  std::vector<float> v;
  Stream s(3, "values");
  for (int i = 0; i < 1000; ++i) v.push_back(static_cast<float>(s.Normal() * 0.2));
  auto half = v;
  learn::EncodeDecode(half, "fp16");
  auto int8 = v;
  learn::EncodeDecode(int8, "int8");
  float max_abs = 0;
  for (float x : v) max_abs = std::max(max_abs, std::fabs(x));
  const float scale = max_abs / 127.0f;
  bool half_changed = false;
  for (size_t i = 0; i < v.size(); ++i) {
    // fp16: 11 significant bits (relative error at most 2^-11), for normal halves.
    CHECK(std::fabs(half[i] - v[i]) <= std::fabs(v[i]) * 0.00049f + 6e-8f);
    CHECK(std::fabs(int8[i] - v[i]) <= 0.5f * scale * 1.0001f);
    half_changed |= half[i] != v[i];
  }
  CHECK(half_changed);
  auto fp32 = v;
  learn::EncodeDecode(fp32, "fp32");
  CHECK(fp32 == v);
}

Config ChannelConfig(const std::string& precision, double loss, double top_fraction) {
  Config c;
  c.channel.precision = precision;
  c.channel.loss = loss;
  c.channel.top_fraction = top_fraction;
  return c;
}

TEST_CASE("channel: loss 1 leaves every ally on the leader's initial network") {
  const Config c = ChannelConfig("fp32", 1.0, 1.0);
  learn::SharingTeam team(learn::TeamSettingsFor(c, 7), c.mutation, c.channel);
  const auto initial = Flat(team.leader());
  team.EndLifetime(0);
  team.EndLifetime(1);
  REQUIRE(team.allies().size() == 4);
  for (const auto& a : team.allies()) CHECK(Flat(a) == initial);
  // Sent, though lost: the bytes are on the channel all the same.
  CHECK(team.cost().bytes_shared == 2 * 4 * team.cost().params_per_copy * 4);
}

TEST_CASE("channel: the whole network at fp32 is the perfect channel, bit for bit") {
  Config perfect;
  // The channel's own path (Transmit) at fp32, whole network, a loss that never happens.
  const Config full = ChannelConfig("fp32", 1e-300, 1.0);  // never lost, yet not "perfect"
  REQUIRE(!full.channel.perfect());
  learn::SharingTeam a(learn::TeamSettingsFor(perfect, 7), perfect.mutation, perfect.channel);
  learn::SharingTeam b(learn::TeamSettingsFor(full, 7), full.mutation, full.channel);
  a.EndLifetime(0);
  b.EndLifetime(0);
  for (size_t i = 0; i < a.allies().size(); ++i) CHECK(Flat(a.allies()[i]) == Flat(b.allies()[i]));
  CHECK(a.cost().bytes_shared == b.cost().bytes_shared);
}

TEST_CASE("channel: bytes are what was sent, and a sparse share moves only the largest changes") {
  learn::QNet sent = MakeNet(1, 7), held = MakeNet(2, 7);
  const int64_t n = learn::CountParameters(sent);
  const int64_t tensors = static_cast<int64_t>(sent->parameters().size());
  Stream loss(0, "loss");
  auto bytes = [&](const std::string& precision, double top) {
    learn::QNet h = learn::DeepCopy(held);
    ChannelParams ch = ChannelConfig(precision, 0.0, top).channel;
    return learn::Transmit(sent, h, ch, loss);
  };
  CHECK(bytes("fp32", 1.0) == 4 * n);
  CHECK(bytes("fp16", 1.0) == 2 * n);
  CHECK(bytes("int8", 1.0) == n + 4 * tensors);
  const int64_t k = static_cast<int64_t>(std::ceil(0.1 * n));
  CHECK(bytes("fp32", 0.1) == k * (4 + 4));
  // The k weights that moved are the ones whose change was largest.
  learn::QNet h = learn::DeepCopy(held);
  learn::Transmit(sent, h, ChannelConfig("fp32", 0.0, 0.1).channel, loss);
  const auto s = Flat(sent), before = Flat(held), after = Flat(h);
  float smallest_moved = 1e30f, largest_kept = 0;
  int64_t moved = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const float change = std::fabs(s[i] - before[i]);
    if (after[i] != before[i]) {
      ++moved;
      smallest_moved = std::min(smallest_moved, change);
      CHECK(after[i] == Approx(s[i]).margin(1e-6));
    } else {
      largest_kept = std::max(largest_kept, change);
    }
  }
  CHECK(moved == k);
  CHECK(smallest_moved >= largest_kept);
  // Nothing sent, nothing moves.
  learn::QNet z = learn::DeepCopy(held);
  CHECK(learn::Transmit(sent, z, ChannelConfig("fp32", 0.0, 0.0).channel, loss) == 0);
  CHECK(Flat(z) == before);
}

}  // namespace
}  // namespace forage
