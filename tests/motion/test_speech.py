"""The robot's voice: espeak-ng says the count and the answers (heard as WAV files whose length is
measured), and the speech node goes on silent when it cannot speak."""

import shutil
import time
import wave

import pytest
from rclpy.parameter import Parameter
from rosutil import publisher_to, ros_context, spin_until
from rps_common.vocabulary import Outcome
from rps_motion.choreography import COUNT_WORDS
from rps_motion.speech import MAX_TEXT, Speaker, clean, espeak_argv
from rps_motion.speech_node import SpeechNode
from std_msgs.msg import String

from rps_common import topics

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="espeak-ng not installed")


def seconds(path) -> float:
    with wave.open(str(path)) as w:
        return w.getnframes() / w.getframerate()


@needs_espeak
def test_the_count_and_the_answers_are_spoken_at_the_length_of_words(tmp_path):
    speaker = Speaker(wav_dir=tmp_path)
    lengths = {}
    for text in (*COUNT_WORDS, *(o.sentence for o in Outcome)):
        wav = speaker.say(text)
        assert speaker.wait() == 0
        lengths[text] = seconds(wav)
    for word in COUNT_WORDS:  # a word, not silence and not a sentence
        assert 0.15 < lengths[word] < 1.0, (word, lengths[word])
    for outcome in Outcome:  # "I win", "you win", "no one wins": longer than a word, under 2 s
        assert max(lengths[w] for w in COUNT_WORDS) * 0.8 < lengths[outcome.sentence] < 2.0
    assert lengths[Outcome.NO_ONE_WINS.sentence] > lengths["go"]


def test_a_sentence_is_cleaned_and_cut_to_the_robot_s_length():
    assert clean("one\x00\n two\t") == "one two"
    assert len(clean("x" * 1000)) == MAX_TEXT
    assert espeak_argv("-v evil", None)[-2:] == ["--", "-v evil"]  # never read as an option


@needs_espeak
def test_a_new_sentence_cuts_the_last_one_short(tmp_path):
    speaker = Speaker()
    speaker.say("one two three four five six seven eight nine ten eleven twelve")
    speaker.say("go")
    assert speaker.cut_short == 1
    speaker.stop()


@needs_espeak
def test_the_speech_node_says_what_is_published_on_ispeak(tmp_path):
    with ros_context() as (ctx, ex):
        node = SpeechNode(context=ctx, parameter_overrides=[Parameter("wav_dir", value=str(tmp_path))])
        helper, pub = publisher_to(ctx, ex, node, String, topics.SPEECH)
        pub.publish(String(data="I win"))
        pub.publish(String(data="   "))
        assert spin_until(ex, lambda: node.counts["spoken"] == 1 and node.counts["rejected"] == 1, timeout=5)
        node.speaker.wait()
        assert seconds(tmp_path / "00000.wav") > 0.3
        node.destroy_node()
        helper.destroy_node()


def test_without_espeak_the_node_warns_once_and_stays_silent():
    with ros_context() as (ctx, ex):
        node = SpeechNode(context=ctx, parameter_overrides=[Parameter("command", value="no-such-espeak-ng")])
        assert node.silent
        helper, pub = publisher_to(ctx, ex, node, String, topics.SPEECH)
        for word in COUNT_WORDS:
            pub.publish(String(data=word))
        assert spin_until(ex, lambda: node.counts["heard"] == 4, timeout=5)
        time.sleep(0.1)
        assert node.counts["spoken"] == 0 and node.speaker.spoken == 0
        node.destroy_node()
        helper.destroy_node()
